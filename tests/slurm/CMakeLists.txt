# The Slurm deployment (deploy/slurm/*.sbatch) on a private single-node Slurm
# cluster that the test starts and stops itself. Needs root: skipped (exit
# 77) without it. Fails, naming deploy/install-deps.sh, when slurm-wlm or
# munge is missing.
add_test(NAME slurm.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh)
set_tests_properties(slurm.sweep PROPERTIES
  LABELS slurm RUN_SERIAL TRUE TIMEOUT 1200 SKIP_RETURN_CODE 77
  ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
