# The process supervisor (library, reused by `pitsense demo`) and the `pitsense-launch`
# executable. The supervisor does process I/O, so it lives here and not in common/.
find_package(Threads REQUIRED)
pitsense_library(NAME supervisor
  SOURCES src/supervisor.cpp
  PUBLIC_LIBS pitsense::launch pitsense::core Threads::Threads)

add_executable(pitsense-launch main.cpp)
target_link_libraries(pitsense-launch PRIVATE pitsense::supervisor pitsense::launch pitsense::bus)
