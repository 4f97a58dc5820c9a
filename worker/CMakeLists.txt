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

# ercs_replay: `ercs-worker replay` (reads the ledger, writes glTF + the HTML
# viewer). Its own library so that ercs_worker, the evaluation library, never
# links SQLite; only the ercs-worker binary does.
find_path(ERCS_TINYGLTF_INCLUDE_DIR tiny_gltf.h)
if(ERCS_TINYGLTF_INCLUDE_DIR)
  include(${CMAKE_SOURCE_DIR}/viewer/viewer.cmake)
  add_library(ercs_replay
    gltf_export.cc
    replay.cc
    ${ERCS_VIEWER_CC})
  target_include_directories(ercs_replay SYSTEM PUBLIC ${ERCS_TINYGLTF_INCLUDE_DIR})
  # consumers that include tiny_gltf.h (tests) see the same configuration
  target_compile_definitions(ercs_replay PUBLIC
    TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE)
  target_link_libraries(ercs_replay
    PUBLIC ercs_worker nlohmann_json::nlohmann_json
    PRIVATE ercs_db CLI11::CLI11)
else()
  message(WARNING "tiny_gltf.h not found (Debian: libtinygltf-dev, see deploy/install-deps.sh); "
                  "building ercs-worker without the replay command")
endif()

add_executable(ercs-worker main.cc)
target_link_libraries(ercs-worker PRIVATE ercs_worker)
if(TARGET ercs_replay)
  target_link_libraries(ercs-worker PRIVATE ercs_replay)
  target_compile_definitions(ercs-worker PRIVATE ERCS_HAVE_REPLAY)
endif()
