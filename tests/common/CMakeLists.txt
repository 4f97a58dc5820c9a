ercs_add_test(ercs_common_test
  SOURCES morphology_parse_test.cc body_plan_test.cc spine_controller_test.cc fitness_test.cc task_test.cc
          perturbation_test.cc
          verification_test.cc sha256_test.cc body_genome_test.cc body_search_test.cc
  LIBS ercs_common LABELS unit)
include(${CMAKE_CURRENT_SOURCE_DIR}/h3_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/findings_tests.cmake)
ercs_add_test(ercs_base_test
  SOURCES rate_limiter_test.cc format_test.cc file_test.cc status_test.cc check_test.cc
  LIBS ercs_os LABELS unit)
# The one process spawner (common/os/subprocess.h): real children of /bin/sh
# and sleep, so not in the unit tier (which starts no child processes).
ercs_add_test(ercs_subprocess_test
  SOURCES subprocess_test.cc
  LIBS ercs_os LABELS integration)
