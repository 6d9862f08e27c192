# Three short random scenes through the whole pipeline (tests/bench/accuracy/run.sh with the
# loose CI bounds of summarize.py). The 30-scene benchmark is `deploy/bench.sh accuracy`.
pitsense_require(integration.accuracy TARGETS pitsense-demo pitsense-sim)
add_test(NAME integration.accuracy.ThreeRandomScenesWithinLooseBounds
  COMMAND ${CMAKE_SOURCE_DIR}/tests/bench/accuracy/run.sh ${CMAKE_BINARY_DIR}/bin
          --seeds 3 --first 101 --duration-cap 25 --out ${CMAKE_BINARY_DIR}/tests/accuracy-run --bounds)
set_tests_properties(integration.accuracy.ThreeRandomScenesWithinLooseBounds PROPERTIES
  TIMEOUT 900 LABELS integration RUN_SERIAL TRUE)
