# tests/master: lease bookkeeping, the board's jobs on the wire, broker over
# loopback sockets, the local worker pool, and the broker with real
# `ercs-worker serve` processes. (The wire codec is tested in tests/proto.)
ercs_add_test(ercs_lease_table_test SOURCES lease_table_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_lease_planner_test SOURCES lease_planner_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_job_wire_test SOURCES job_wire_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_body_search_fitness_test SOURCES body_search_fitness_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_job_key_test SOURCES job_key_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_sweep_board_test SOURCES sweep_board_test.cc LIBS ercs_master LABELS unit)
ercs_add_test(ercs_sweep_extension_test SOURCES sweep_extension_test.cc LIBS ercs_master LABELS unit)
# fallback for reading deploy/sweeps when ERCS_SOURCE_DIR is not in the environment
target_compile_definitions(ercs_sweep_extension_test PRIVATE ERCS_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
ercs_add_test(ercs_broker_test SOURCES broker_test.cc LIBS ercs_master LABELS integration)
ercs_add_test(ercs_launcher_test SOURCES launcher_test.cc LIBS ercs_master LABELS integration)
ercs_add_test(ercs_broker_worker_test SOURCES broker_worker_test.cc LIBS ercs_master LABELS integration)
# The real-worker test runs `ercs-worker serve` from the build's bin dir.
if(TARGET ercs-worker)
  add_dependencies(ercs_broker_worker_test ercs-worker)
endif()
# CURVE access control: key files, bind rules, the ZAP handler over loopback,
# and the binaries' refusals (runs ercs-master and ercs-worker from bin).
ercs_add_test(ercs_curve_test SOURCES curve_test.cc LIBS ercs_master LABELS integration)
foreach(binary ercs-master ercs-worker)
  if(TARGET ${binary})
    add_dependencies(ercs_curve_test ${binary})
  endif()
endforeach()
# SweepBoard alone over a real ledger (elite cache, resume, quarantine, failed
# batches): no sockets, a few seconds.
ercs_add_test(ercs_sweep_board_unit_test SOURCES sweep_board_unit_test.cc LIBS ercs_master LABELS unit)
# SweepBoard's verification (sweep_board_verification.cc) with workers played
# by the test: champion checks, quarantine by two agreeing workers, one worker.
ercs_add_test(ercs_sweep_board_verification_test SOURCES sweep_board_verification_test.cc LIBS ercs_master LABELS unit)
