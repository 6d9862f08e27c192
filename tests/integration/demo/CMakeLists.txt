# The main job as a test: a short demo of the paper scene (one sweep, simulated time).
pitsense_require(integration.demo TARGETS pitsense-demo)
add_test(NAME integration.demo.ShortPaperSceneMeetsThePaperBound
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/tests/demo-run)
set_tests_properties(integration.demo.ShortPaperSceneMeetsThePaperBound PROPERTIES
  TIMEOUT 300 LABELS integration RUN_SERIAL TRUE)
