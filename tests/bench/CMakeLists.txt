# tests/bench: Google Benchmark binaries and the benchmark scripts (not ctest
# tests, except one smoke test labelled `bench`). See BENCHMARKS.md.
find_package(benchmark REQUIRED)
add_executable(ercs-bench-sim sim_bench.cc)
target_link_libraries(ercs-bench-sim PRIVATE ercs_sim benchmark::benchmark)

# Physics settings compared side by side (interleaved medians).
add_executable(ercs-bench-physics physics_choice.cc)
target_link_libraries(ercs-bench-physics PRIVATE ercs_sim)
add_test(NAME bench.physics_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/physics_smoke_test.sh)
set_tests_properties(bench.physics_smoke PROPERTIES LABELS bench TIMEOUT 240
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# Cost of one evaluation against the number of parts (generated families).
add_executable(ercs-bench-growth growth_bench.cc)
target_link_libraries(ercs-bench-growth PRIVATE ercs_sim benchmark::benchmark)

# The in-process loop over a sweep's stored evaluations: needs the worker's
# RunJob (job_runner.cc) and the ledger, so it links both ercs_serve and ercs_ledger.
if(TARGET ercs_ledger)
  add_executable(ercs-bench-inprocess inprocess_bench.cc)
  target_link_libraries(ercs-bench-inprocess PRIVATE ercs_serve ercs_ledger ercs_proto CLI11::CLI11
                                                     nlohmann_json::nlohmann_json)
  add_test(NAME bench.inprocess_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/inprocess_smoke_test.sh)
  set_tests_properties(bench.inprocess_smoke PROPERTIES
    LABELS bench RUN_SERIAL TRUE TIMEOUT 120
    ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# Fidelity of cheaper physics settings (rank correlation against a fine
# reference) and sensitivity of the study's findings to invented constants
# (issue 14; docs/fidelity-and-sensitivity.md). Each has a tiny smoke test.
add_executable(ercs-bench-fidelity fidelity_bench.cc)
target_link_libraries(ercs-bench-fidelity PRIVATE ercs_sim Threads::Threads)
add_test(NAME bench.fidelity_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fidelity_smoke_test.sh)
set_tests_properties(bench.fidelity_smoke PROPERTIES LABELS bench TIMEOUT 120
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.drive_calibration_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/drive_calibration_smoke_test.sh)
set_tests_properties(bench.drive_calibration_smoke PROPERTIES LABELS bench TIMEOUT 240
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.load_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/load_smoke_test.sh)
set_tests_properties(bench.load_smoke PROPERTIES LABELS bench TIMEOUT 240
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_executable(ercs-bench-sensitivity sensitivity_bench.cc)
target_link_libraries(ercs-bench-sensitivity PRIVATE ercs_sim Threads::Threads)
add_test(NAME bench.sensitivity_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sensitivity_smoke_test.sh)
set_tests_properties(bench.sensitivity_smoke PROPERTIES LABELS bench TIMEOUT 120
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.dashboard_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_smoke_test.sh)
set_tests_properties(bench.dashboard_smoke PROPERTIES LABELS bench RUN_SERIAL TRUE TIMEOUT 240
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.body_search_busy_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/body_search_busy_smoke_test.sh)
set_tests_properties(bench.body_search_busy_smoke PROPERTIES LABELS bench RUN_SERIAL TRUE TIMEOUT 300
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.scene_calibration_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scene_calibration_smoke_test.sh)
set_tests_properties(bench.scene_calibration_smoke PROPERTIES LABELS bench TIMEOUT 240
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME bench.body_finding_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/body_finding_smoke_test.sh)
set_tests_properties(bench.body_finding_smoke PROPERTIES LABELS bench TIMEOUT 300
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
