# The include layering of ARCHITECTURE.md, checked over the source tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layering.EveryIncludeFollowsTheTable
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${CMAKE_SOURCE_DIR})
add_test(NAME Layering.ForbiddenIncludeIsReported
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py --self-test)
set_tests_properties(Layering.EveryIncludeFollowsTheTable Layering.ForbiddenIncludeIsReported
  PROPERTIES LABELS unit)
add_test(NAME Layering.WorkerLinksNoSqlite
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_links.sh $<TARGET_FILE:ercs-worker>)
set_tests_properties(Layering.WorkerLinksNoSqlite PROPERTIES LABELS unit)
