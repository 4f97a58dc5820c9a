# tests/worker: the Bullet world, evaluations and the ercs-worker commands.
ercs_add_test(ercs_animat_world_test
  SOURCES animat_world_test.cc
  LIBS ercs_worker LABELS worker)
ercs_add_test(ercs_evaluate_test
  SOURCES evaluate_test.cc
  LIBS ercs_worker LABELS worker)
ercs_add_test(ercs_worker_cli_test
  SOURCES worker_cli_test.cc
  LIBS ercs_worker nlohmann_json::nlohmann_json LABELS worker)
# The process tests run the real binary.
add_dependencies(ercs_worker_cli_test ercs-worker)
