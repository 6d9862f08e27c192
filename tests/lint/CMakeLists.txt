# Layering rules (DESIGN §2, STYLE §2) as tests.
add_test(NAME lint.NoDdsOrGeneratedHeadersOutsideBus
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${CMAKE_SOURCE_DIR})
add_test(NAME lint.NoSocketOrFileIoInAlgorithms
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_pure.sh ${CMAKE_SOURCE_DIR})
add_test(NAME lint.TestFileNamesAndComponentReadmes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.sh ${CMAKE_SOURCE_DIR})
