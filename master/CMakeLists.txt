# ercs_master: the GA sweep runner, the ZeroMQ broker, and the ercs-master binary.
set(ERCS_MASTER_SOURCES
  body_search.cc
  broker.cc
  broker_leases.cc
  broker_messages.cc
  job_key.cc
  launcher.cc
  lease_planner.cc
  lease_table.cc
  local_worker_keys.cc
  master_access.cc
  panel_board.cc
  panel_runner.cc
  sweep_board.cc
  sweep_board_progress.cc
  sweep_extension.cc
  sweep_resolve.cc
  sweep_board_verification.cc
  sweep_runner.cc
  zap_handler.cc)

add_library(ercs_master ${ERCS_MASTER_SOURCES})
ercs_include_root(ercs_master master)
target_link_libraries(ercs_master PUBLIC ercs_common ercs_os ercs_proto ercs_ledger cppzmq spdlog::spdlog Threads::Threads)
target_compile_definitions(ercs_master PRIVATE ERCS_BULLET_VERSION="${BULLET_VERSION}")

add_executable(ercs-master main.cc)
target_link_libraries(ercs-master PRIVATE ercs_master CLI11::CLI11)
