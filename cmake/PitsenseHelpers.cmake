# Small helpers shared by every component. Keep this file short.

# Adds every immediate sub-folder of DIR that has a CMakeLists.txt, in sorted order.
function(pitsense_add_subdirs dir)
  if(NOT IS_DIRECTORY ${CMAKE_SOURCE_DIR}/${dir})
    return()
  endif()
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
    return()
  endif()
  file(GLOB children RELATIVE ${CMAKE_SOURCE_DIR}/${dir} ${CMAKE_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

# pitsense_library(NAME name SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Creates pitsense_<name> with the alias pitsense::<name>; public headers in include/.
function(pitsense_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  if(A_SOURCES)
    add_library(pitsense_${A_NAME} STATIC ${A_SOURCES})
    target_include_directories(pitsense_${A_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(pitsense_${A_NAME} PUBLIC ${A_PUBLIC_LIBS} PRIVATE ${A_PRIVATE_LIBS})
    set_target_properties(pitsense_${A_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(pitsense_${A_NAME} INTERFACE)
    target_include_directories(pitsense_${A_NAME} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(pitsense_${A_NAME} INTERFACE ${A_PUBLIC_LIBS})
  endif()
  add_library(pitsense::${A_NAME} ALIAS pitsense_${A_NAME})
endfunction()

# pitsense_gtest(NAME name SOURCES ... LIBS ... [LABELS ...])
# One executable, every TEST() its own CTest entry (gtest_discover_tests).
function(pitsense_gtest)
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${A_NAME} PRIVATE
    PITSENSE_FIXTURES_DIR="${PITSENSE_FIXTURES_DIR}"
    PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PITSENSE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # A list of labels must reach set_tests_properties as one escaped argument.
  string(REPLACE ";" "\\;" labels "${A_LABELS}")
  gtest_discover_tests(${A_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${labels}")
endfunction()

# pitsense_require(WHO TARGETS t... | DIRS d...): stops the configure step when a target WHO
# needs was not defined (TARGETS: defined earlier, i.e. common/ for services, services/ for
# tests) or a component folder is absent (DIRS: for libraries defined later in common/). A
# component is never dropped silently: every library calls find_package(... REQUIRED), so a
# missing Debian package fails there by name; this names what is missing inside the tree.
function(pitsense_require who)
  cmake_parse_arguments(A "" "" "TARGETS;DIRS" ${ARGN})
  set(missing)
  foreach(t IN LISTS A_TARGETS)
    if(NOT TARGET ${t})
      list(APPEND missing "target ${t}")
    endif()
  endforeach()
  foreach(d IN LISTS A_DIRS)
    if(NOT EXISTS ${CMAKE_SOURCE_DIR}/${d}/CMakeLists.txt)
      list(APPEND missing "component ${d}")
    endif()
  endforeach()
  if(missing)
    list(JOIN missing ", " text)
    message(FATAL_ERROR "${who} needs ${text}, which this build does not define; run "
      "deploy/install-deps.sh and check the configure output above for the package that is missing")
  endif()
endfunction()
