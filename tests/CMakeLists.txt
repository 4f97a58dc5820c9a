# ercs_add_test(NAME SOURCES... LIBS libs... [LABELS labels...])
function(ercs_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
    ENVIRONMENT_MODIFICATION "ERCS_SOURCE_DIR=set:${CMAKE_SOURCE_DIR}")
endfunction()

add_subdirectory(common)
add_subdirectory(worker)
add_subdirectory(db)
add_subdirectory(master)
add_subdirectory(e2e)
add_subdirectory(slurm)
add_subdirectory(deploy)
add_subdirectory(multihost)
add_subdirectory(faults)
add_subdirectory(replay)
if(ERCS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
