# tests/worker: the Bullet world, evaluations, the ercs-worker commands and
# the serve loop.
ercs_add_test(ercs_animat_world_test
  SOURCES animat_world_test.cc
  LIBS ercs_sim LABELS worker)
ercs_add_test(ercs_drive_test
  SOURCES drive_test.cc
  LIBS ercs_sim LABELS worker)
ercs_add_test(ercs_evaluate_test
  SOURCES evaluate_test.cc
  LIBS ercs_sim LABELS worker)
ercs_add_test(ercs_worker_cli_test
  SOURCES worker_cli_test.cc
  LIBS ercs_worker_cli nlohmann_json::nlohmann_json LABELS worker)
# The process tests run the real binary.
add_dependencies(ercs_worker_cli_test ercs-worker)
# Job running, the evaluator pool and the serve loop against a bare ROUTER on
# loopback, in process, with a clock the test moves.
ercs_add_test(ercs_serve_test
  SOURCES job_runner_test.cc evaluator_pool_test.cc serve_test.cc
  LIBS ercs_serve LABELS worker)
