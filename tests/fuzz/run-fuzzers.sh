#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) with clang into build-fuzz/ and
# runs each for a bounded time on a copy of its seed corpus
# (tests/fuzz/corpus/<harness>/, never written to). Fails if any harness
# finds a crash, a sanitizer report, a leak, a timeout or an out-of-memory,
# and prints the reproducer's path and the command that replays it.
#
#   tests/fuzz/run-fuzzers.sh                       # every harness, 60 s each
#   ERCS_FUZZ_SECONDS=600 tests/fuzz/run-fuzzers.sh broker
#
# Work (grown corpus, artifacts, logs) goes to build-fuzz/runs/<harness>/,
# emptied at each run; ERCS_FUZZ_OUT moves it.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
seconds=${ERCS_FUZZ_SECONDS:-60}
out=${ERCS_FUZZ_OUT:-$root/build-fuzz/runs}
harnesses=(morphology sweep_config broker job)
if (($#)); then harnesses=("$@"); fi

command -v clang++ >/dev/null || { echo "run-fuzzers.sh: clang++ not found (deploy/install-deps.sh installs it)" >&2; exit 1; }
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DERCS_BUILD_FUZZERS=ON -DERCS_BUILD_TESTS=OFF -DERCS_BUILD_BENCHMARKS=OFF >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("ercs_fuzz_$h"); done
ninja -C build-fuzz -j"$(nproc)" "${targets[@]}"

export UBSAN_OPTIONS="print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
failed=0
for h in "${harnesses[@]}"; do
  work=$out/$h
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp "tests/fuzz/corpus/$h/"* "$work/corpus/"
  binary=$root/build-fuzz/bin/ercs_fuzz_$h
  echo "== fuzzing $h for ${seconds} s (log: $work/log)"
  dict=()
  if [ -f "tests/fuzz/$h.dict" ]; then dict=(-dict="$root/tests/fuzz/$h.dict"); fi
  # new inputs go into the copy (the first corpus folder), findings into artifacts/
  if "$binary" -max_total_time="$seconds" -max_len=4096 -timeout=20 -rss_limit_mb=2048 "${dict[@]}" \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log" 2>&1; then
    rc=0
  else
    rc=$?
  fi
  # the last status line: executions, coverage (cov: edges, ft: features), corpus
  grep -E '^#[0-9]+' "$work/log" | tail -1 || true
  grep -E 'stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$work/log" || true
  shopt -s nullglob
  artifacts=("$work/artifacts/"*)
  shopt -u nullglob
  if ((rc != 0 || ${#artifacts[@]})); then
    failed=1
    echo "FAIL: $h (exit status $rc)"
    grep -E -A40 '^==[0-9]+==ERROR|invariant broken|_fuzzer: |runtime error' "$work/log" | head -80 || tail -40 "$work/log"
    for a in "${artifacts[@]}"; do
      echo "reproducer: $a"
      echo "replay:     $binary $a"
    done
  fi
done
exit "$failed"
