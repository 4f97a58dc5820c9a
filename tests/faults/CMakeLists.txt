# Fault-injection suite (ctest -L faults): real ercs-master and ercs-worker
# processes on this machine, with workers killed, stopped and cut off, the
# master killed, the disk filled and a poisoned chromosome; every case ends
# by comparing the export with a fault-free run and checking the database's
# integrity. The fault-free run is made once per ctest run by the
# faults.reference fixture. Cases that need root (mounts, network
# namespaces, /proc/PID/syscall) are skipped without it (exit 77, with a
# message saying why).
#
# Timeouts are generous (AddressSanitizer runs are about 3x slower); the
# cases wait on conditions, not on fixed sleeps, except where the fault is a
# duration (the 30 s partition).
set(ERCS_FAULTS_ENV
  "ERCS_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
  "ERCS_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "ERCS_FAULTS_REFERENCE_DIR=${CMAKE_CURRENT_BINARY_DIR}/reference")

# The fault-free runs: faults.reference (faults.toml, every case but the
# storm; one worker) and faults.reference_storm (storm.toml, the longest
# sweep; two workers, results do not depend on the count); they can run side
# by side.
add_test(NAME faults.reference COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference.sh faults 1)
add_test(NAME faults.reference_storm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference.sh storm 2)
set_tests_properties(faults.reference PROPERTIES FIXTURES_SETUP faults_reference)
set_tests_properties(faults.reference_storm PROPERTIES FIXTURES_SETUP faults_reference_storm)
set_tests_properties(faults.reference faults.reference_storm PROPERTIES
  LABELS faults TIMEOUT 300 ENVIRONMENT "${ERCS_FAULTS_ENV}")

file(GLOB ERCS_FAULTS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.sh)
foreach(script ${ERCS_FAULTS_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME faults.${name} COMMAND bash ${script})
  set_tests_properties(faults.${name} PROPERTIES
    LABELS faults TIMEOUT 400 FIXTURES_REQUIRED faults_reference SKIP_RETURN_CODE 77
    ENVIRONMENT "${ERCS_FAULTS_ENV}")
endforeach()
set_tests_properties(faults.worker_kill_storm_test faults.churn_test PROPERTIES FIXTURES_REQUIRED faults_reference_storm)

# A worker that misbehaves on purpose (hoards jobs, lies), for the cases that
# need one; a bare DEALER, test only (never installed).
add_executable(ercs-rogue-worker rogue_worker.cc)
target_link_libraries(ercs-rogue-worker PRIVATE ercs_proto ercs_common)
