# python/ercs and examples/ (label `python`): the package against a real
# ledger made by a real sweep, and every example script run as documented.
add_test(NAME python.package_and_examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_test.sh)
set_tests_properties(python.package_and_examples PROPERTIES
  LABELS python TIMEOUT 600
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
