#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer:
# configures build-asan/ with -DERCS_SANITIZE=ON (every target, so the
# binaries the integration tests start from ERCS_BIN_DIR are sanitized too),
# builds it and runs every ctest test there. Any sanitizer report aborts the
# process that hit it, so the test fails. Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
deploy/install-deps.sh
# benchmarks are not tests; they only cost build time here
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DERCS_SANITIZE=ON \
  -DERCS_BUILD_BENCHMARKS=OFF >/dev/null
# the environment is set before the build too: gtest_discover_tests runs the
# sanitized test binaries at build time
# - halt_on_error: the first finding ends the process (with exit code 1 unless
#   a test expects that code: then the report on stderr still shows it)
# - detect_leaks: LeakSanitizer at exit; third-party leaks are suppressed one
#   by one in deploy/sanitizers/lsan.supp
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_odr_violation=2${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$root/deploy/sanitizers/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
ninja -C build-asan -j"$(nproc)"
cd build-asan
# slower than the plain build (about 2x in the simulation): a longer default
# per-test timeout than run-tests.sh's 600 s; tests with their own TIMEOUT
# property keep it
ctest --output-on-failure --timeout 1200 -j2 "$@"
