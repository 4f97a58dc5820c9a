# Multi-host test: master and workers in three network namespaces, over CURVE.
# Needs root (ip netns); exits 77 (skipped) otherwise.
add_test(NAME multihost.multihost_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh)
set_tests_properties(multihost.multihost_test PROPERTIES
  LABELS multihost RUN_SERIAL TRUE TIMEOUT 900 SKIP_RETURN_CODE 77
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
