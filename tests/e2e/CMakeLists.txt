# End-to-end tests: real ercs-master and ercs-worker processes on loopback.
file(GLOB ERCS_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.sh)
foreach(script ${ERCS_E2E_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME e2e.${name} COMMAND bash ${script})
  set_tests_properties(e2e.${name} PROPERTIES
    LABELS e2e TIMEOUT 600
    ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()
