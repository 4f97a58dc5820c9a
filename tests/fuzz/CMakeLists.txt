# tests/fuzz: libFuzzer harnesses (ERCS_BUILD_FUZZERS=ON, clang only; the
# top-level CMakeLists.txt instruments every library). Run them with
# tests/fuzz/run-fuzzers.sh; seeds are in tests/fuzz/corpus/<harness>/.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include/ercs_tests)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/tests ${CMAKE_BINARY_DIR}/include/ercs_tests/tests SYMBOLIC)
include_directories(${CMAKE_BINARY_DIR}/include/ercs_tests)

function(ercs_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

ercs_add_fuzzer(ercs_fuzz_morphology SOURCES morphology_fuzzer.cc LIBS ercs_common)
ercs_add_fuzzer(ercs_fuzz_sweep_config SOURCES sweep_config_fuzzer.cc LIBS ercs_common)
ercs_add_fuzzer(ercs_fuzz_broker SOURCES broker_fuzzer.cc LIBS ercs_master)
ercs_add_fuzzer(ercs_fuzz_job SOURCES job_fuzzer.cc LIBS ercs_serve)

# Regenerate the broker's and the job's seeds (plain programs, not fuzzers).
add_executable(ercs_fuzz_make_broker_seeds make_broker_seeds.cc)
target_link_libraries(ercs_fuzz_make_broker_seeds PRIVATE ercs_master)
add_executable(ercs_fuzz_make_job_seeds make_job_seeds.cc)
target_link_libraries(ercs_fuzz_make_job_seeds PRIVATE ercs_common ercs_proto)
