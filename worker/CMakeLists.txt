# The worker, in layers (ARCHITECTURE.md):
#   ercs_sim         the Bullet simulation of one evaluation; no sockets
#   ercs_worker_cli  `describe` and `eval` (read morphology files)
#   ercs_serve       `serve`: jobs off the wire, evaluation threads, the socket
#   ercs_replay      `replay` (a job file in, glTF + the HTML viewer out; never a ledger)
# and the ercs-worker binary, which links them all.

add_library(ercs_sim
  animat_world.cc
  evaluate.cc)
# every worker library includes its headers as "worker/name.h"
ercs_include_root(ercs_sim worker)
target_link_libraries(ercs_sim PUBLIC ercs_common PkgConfig::BULLET)

add_library(ercs_worker_cli worker_cli.cc)
target_link_libraries(ercs_worker_cli
  PUBLIC ercs_sim
  PRIVATE ercs_os CLI11::CLI11 nlohmann_json::nlohmann_json)

# The physics fingerprint (physics_fingerprint.h) names the compiler and the
# flags this build used.
string(TOUPPER "${CMAKE_BUILD_TYPE}" ERCS_BUILD_TYPE_UPPER)
set(ERCS_FINGERPRINT_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${ERCS_BUILD_TYPE_UPPER}}")
configure_file(physics_build.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/worker/physics_build.h @ONLY)

add_library(ercs_serve
  evaluator_pool.cc
  job_runner.cc
  master_connection.cc
  physics_fingerprint.cc
  serve.cc
  serve_cli.cc
  serve_loop.cc)
target_link_libraries(ercs_serve
  PUBLIC ercs_sim ercs_proto cppzmq ercs_os
  PRIVATE CLI11::CLI11)
target_include_directories(ercs_serve PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# ercs_replay: its own library for tinygltf and the viewer; it runs jobs
# through ercs_serve's checks (PrepareJob) and links no SQLite.
include(${CMAKE_SOURCE_DIR}/viewer/viewer.cmake)
find_path(ERCS_TINYGLTF_INCLUDE_DIR tiny_gltf.h)
if(ERCS_TINYGLTF_INCLUDE_DIR)
  add_library(ercs_replay
    gait_still.cc
    gltf_export.cc
    replay.cc
    ${ERCS_VIEWER_CC})
  target_include_directories(ercs_replay SYSTEM PUBLIC ${ERCS_TINYGLTF_INCLUDE_DIR})
  # consumers that include tiny_gltf.h (tests) see the same configuration
  target_compile_definitions(ercs_replay PUBLIC
    TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE)
  target_link_libraries(ercs_replay
    PUBLIC ercs_sim nlohmann_json::nlohmann_json
    PRIVATE ercs_serve ercs_proto ercs_os CLI11::CLI11)
else()
  message(WARNING "tiny_gltf.h not found (Debian: libtinygltf-dev, see deploy/install-deps.sh); "
                  "building ercs-worker without the replay command")
endif()

add_executable(ercs-worker main.cc)
target_link_libraries(ercs-worker PRIVATE ercs_worker_cli ercs_serve)
if(TARGET ercs_replay)
  target_link_libraries(ercs-worker PRIVATE ercs_replay)
  target_compile_definitions(ercs-worker PRIVATE ERCS_HAVE_REPLAY)
endif()
