# ercs_add_test(NAME SOURCES... LIBS libs... [LABELS labels...])
#
# Labels: `unit` marks the fast tier (`ninja ercs_unit_tests && ctest -L unit`,
# seconds): tests of one library's logic in one process, with no sockets, no
# child processes, no physics runs and nothing that waits on time; a temporary
# folder with a SQLite file is fine. Everything else has the label of its
# area (db, worker, integration, e2e, faults, replay, ...).
function(ercs_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if("unit" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY ERCS_UNIT_TESTS ${name})
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES
    ENVIRONMENT "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
    ENVIRONMENT_MODIFICATION "ERCS_SOURCE_DIR=set:${CMAKE_SOURCE_DIR}")
  # Labels go on after discovery: CMake 3.25's gtest_discover_tests cannot
  # pass a list (two labels) through PROPERTIES. ctest includes this file
  # after the discovered tests' (${name}_TESTS lists them).
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
    "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

# Tests include their shared helpers as "tests/<folder>/name.h" and the
# libraries they link, nothing else.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include/ercs_tests)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/tests ${CMAKE_BINARY_DIR}/include/ercs_tests/tests SYMBOLIC)
include_directories(${CMAKE_BINARY_DIR}/include/ercs_tests)

add_subdirectory(common)
add_subdirectory(layering)
add_subdirectory(proto)
add_subdirectory(worker)
add_subdirectory(db)
add_subdirectory(master)
add_subdirectory(e2e)
add_subdirectory(python)
add_subdirectory(slurm)
add_subdirectory(deploy)
add_subdirectory(multihost)
add_subdirectory(faults)
add_subdirectory(replay)
if(ERCS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Builds the fast tier's binaries only: `ninja ercs_unit_tests && ctest -L unit`.
get_property(_unit_tests GLOBAL PROPERTY ERCS_UNIT_TESTS)
add_custom_target(ercs_unit_tests)
if(_unit_tests)
  add_dependencies(ercs_unit_tests ${_unit_tests})
endif()

