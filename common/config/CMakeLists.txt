find_package(yaml-cpp REQUIRED)
pitsense_library(NAME config SOURCES src/config.cpp PUBLIC_LIBS pitsense::core yaml-cpp)
