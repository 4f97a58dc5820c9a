# ercs_common: the pure core (morphology language, body plans, controllers,
# fitness maths, GA operators, sweep configuration). No Bullet, no I/O.

# The shipped morphology files are compiled in, so built-in names work
# wherever the binaries are copied.
file(GLOB ERCS_MORPHOLOGY_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/morphologies/*.ercs)
set(ERCS_BUILTINS_CC ${CMAKE_CURRENT_BINARY_DIR}/builtin_morphologies.cc)
add_custom_command(
  OUTPUT ${ERCS_BUILTINS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ERCS_BUILTINS_CC} -DDIR=${CMAKE_SOURCE_DIR}/morphologies
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_morphologies.cmake
  DEPENDS ${ERCS_MORPHOLOGY_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_morphologies.cmake
  COMMENT "Embedding built-in morphologies" VERBATIM)

add_library(ercs_common
  body_genome.cc
  body_search.cc
  body_plan.cc
  check.cc
  eval_limit.cc
  findings.cc
  format.cc
  fitness.cc
  cmaes.cc
  ga.cc
  log.cc
  genes.cc
  job.cc
  morphology_parse.cc
  optimizer.cc
  perturbation.cc
  rate_limiter.cc
  rng.cc
  search_strategy.cc
  sha256.cc
  simulation_limits.cc
  spine_controller.cc
  sweep_config.cc
  sweep_experiments.cc
  task.cc
  verification.cc
  ${ERCS_BUILTINS_CC}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cc)
ercs_include_root(ercs_common common)
target_link_libraries(ercs_common PUBLIC Eigen3::Eigen spdlog::spdlog PRIVATE PkgConfig::TOMLPP PkgConfig::SODIUM Boost::headers)
# the version as a definition (it changes with a release); the revision in
# one generated file (common/build_info.h)
target_compile_definitions(ercs_common PUBLIC ERCS_VERSION="${PROJECT_VERSION}")
configure_file(build_info.cc.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cc @ONLY)

add_subdirectory(os)
