# Static checks of the deployment files (deploy/systemd, deploy/k8s).
add_test(NAME deploy.files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_files_test.sh)
set_tests_properties(deploy.files PROPERTIES
  LABELS deploy TIMEOUT 300
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
