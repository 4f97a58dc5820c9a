# ercs_worker: Bullet simulation of one job, and the ercs-worker binary.
add_library(ercs_worker
  animat_world.cc
  evaluate.cc
  worker_cli.cc)
target_link_libraries(ercs_worker
  PUBLIC ercs_common PkgConfig::BULLET spdlog::spdlog
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)

# The serve command (another owner) joins the library once its file exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/serve.cc)
  target_sources(ercs_worker PRIVATE serve.cc)
  target_link_libraries(ercs_worker PUBLIC cppzmq ercs_proto)
  target_compile_definitions(ercs_worker PUBLIC ERCS_HAVE_SERVE)
endif()

add_executable(ercs-worker main.cc)
target_link_libraries(ercs-worker PRIVATE ercs_worker)
