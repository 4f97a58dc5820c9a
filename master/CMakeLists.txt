# ercs_master: the GA sweep runner, the ZeroMQ broker, and the ercs-master binary.
set(ERCS_MASTER_SOURCES
  broker.cc
  job_wire.cc
  launcher.cc
  lease_table.cc
  local_worker_keys.cc
  master_access.cc
  zap_handler.cc)
# Written by the lead; picked up as soon as they exist.
foreach(lead_file sweep_board.cc sweep_runner.cc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lead_file})
    list(APPEND ERCS_MASTER_SOURCES ${lead_file})
  endif()
endforeach()

add_library(ercs_master ${ERCS_MASTER_SOURCES})
target_link_libraries(ercs_master PUBLIC ercs_common ercs_os ercs_proto cppzmq spdlog::spdlog Threads::Threads)
target_compile_definitions(ercs_master PRIVATE ERCS_BULLET_VERSION="${BULLET_VERSION}")
if(TARGET ercs_db)
  target_link_libraries(ercs_master PUBLIC ercs_db)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
  add_executable(ercs-master main.cc)
  target_link_libraries(ercs-master PRIVATE ercs_master CLI11::CLI11)
endif()
