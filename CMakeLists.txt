# pitsense — perception for an autonomous electric mining shovel.
# Layers (DESIGN §2): idl/ -> common/ (pure libraries; DDS only in common/bus) -> services/.
cmake_minimum_required(VERSION 3.25)
project(pitsense VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(PITSENSE_WERROR "Treat warnings as errors (on in CI)" OFF)
option(PITSENSE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PITSENSE_BUILD_TESTS "Build the tests" ON)
option(PITSENSE_BUILD_BENCH "Build the benchmarks (tests/bench; pulls in PCL, Open3D, CGAL)" OFF)
option(PITSENSE_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(PITSENSE_PURE_ONLY
  "Only the pure libraries that need no compiled third-party code but yaml-cpp, and their tests (tests/cross: the aarch64 build)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
# No fused multiply-add unless the code asks for one. x86-64's baseline has no FMA, so this
# changes nothing there; on aarch64 (FMA in the baseline) GCC would otherwise contract a * b + c
# wherever it likes, differently in scalar and vector forms of one computation, and the
# algorithms' outputs would depend on the CPU and on batching (tests/cross found it in the
# four-lane eigen solver).
add_compile_options(-ffp-contract=off)
if(PITSENSE_WERROR)
  add_compile_options(-Werror)
endif()
if(PITSENSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(PitsenseHelpers)

set(PITSENSE_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Path to the shared/ folder (fixtures)")
get_filename_component(PITSENSE_SHARED_DIR "${PITSENSE_SHARED_DIR}" ABSOLUTE)
set(PITSENSE_FIXTURES_DIR "${PITSENSE_SHARED_DIR}/fixtures")

if(PITSENSE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# The cross check (tests/cross/run.sh) builds the algorithms for another CPU: no DDS, PCL,
# GeographicLib or service is needed there. The pure libraries it leaves out (geo, sim, eval:
# GeographicLib; io: PCL) and the services are not cross-tested.
if(PITSENSE_PURE_ONLY)
  foreach(dir common/core common/msgs common/config common/codec common/timesync common/assembly
          common/cloud)
    add_subdirectory(${dir})
  endforeach()
  if(PITSENSE_BUILD_TESTS)
    foreach(dir core config codec timesync assembly cloud)
      add_subdirectory(tests/unit/${dir})
    endforeach()
    add_subdirectory(tests/conformance/codec)
  endif()
  return()
endif()

# Every library and service is its own folder with its own CMakeLists.txt; they are picked up
# here so that parallel work on separate components never edits this file.
pitsense_add_subdirs(idl)
pitsense_add_subdirs(common)
pitsense_add_subdirs(services)
if(PITSENSE_BUILD_TESTS)
  pitsense_add_subdirs(tests/unit)
  pitsense_add_subdirs(tests/conformance)
  pitsense_add_subdirs(tests/integration)
  add_subdirectory(tests/lint)
endif()
if(PITSENSE_BUILD_BENCH)
  pitsense_add_subdirs(tests/bench)
endif()
if(PITSENSE_BUILD_FUZZ)
  pitsense_add_subdirs(tests/fuzz)
endif()
