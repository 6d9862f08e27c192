pitsense_library(NAME core SOURCES src/time.cpp src/error.cpp src/memory.cpp)
