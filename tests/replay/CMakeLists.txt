# Replay tests: `ercs-worker replay` on sweeps run by the real ercs-master.
# One fixture test makes the databases (make_dbs.sh, ~3 s); the gtests and the
# headless-browser test read them from ERCS_REPLAY_DB_DIR.
if(NOT TARGET ercs_replay)
  message(STATUS "tests/replay: skipped (ercs-worker has no replay command in this build)")
  return()
endif()

# absolute paths, so that this file also works when include()d
set(_here ${CMAKE_SOURCE_DIR}/tests/replay)
set(ERCS_REPLAY_DB_DIR ${CMAKE_BINARY_DIR}/tests/replay/dbs)
set(_replay_env "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR};ERCS_REPLAY_DB_DIR=${ERCS_REPLAY_DB_DIR}")

add_test(NAME replay.make_dbs COMMAND bash ${_here}/make_dbs.sh ${ERCS_REPLAY_DB_DIR})
set_tests_properties(replay.make_dbs PROPERTIES
  FIXTURES_SETUP ercs_replay_dbs LABELS replay TIMEOUT 300 ENVIRONMENT "${_replay_env}")

add_executable(replay_test ${_here}/replay_test.cc)
target_link_libraries(replay_test PRIVATE ercs_replay ercs_ledger GTest::gtest GTest::gtest_main)
# defaults for the environment (gtest_discover_tests cannot pass a list of variables)
target_compile_definitions(replay_test PRIVATE
  ERCS_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin" ERCS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ERCS_TEST_DB_DIR="${ERCS_REPLAY_DB_DIR}")
gtest_discover_tests(replay_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS replay FIXTURES_REQUIRED ercs_replay_dbs)

# the exporter alone (no processes, no databases)
ercs_add_test(gltf_export_test SOURCES ${_here}/gltf_export_test.cc LIBS ercs_replay ercs_worker_cli LABELS replay unit)

# The bundled viewer in headless Chromium (skipped, exit 77, without chromium).
get_property(_have_viewer GLOBAL PROPERTY ERCS_HAVE_VIEWER)
if(_have_viewer)
  add_test(NAME replay.browser COMMAND bash ${_here}/browser_test.sh)
  set_tests_properties(replay.browser PROPERTIES
    FIXTURES_REQUIRED ercs_replay_dbs LABELS "replay;browser" TIMEOUT 900 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "${_replay_env}")
endif()
