#!/usr/bin/env bash
# Small run of ercs-bench-physics (BENCHMARKS.md section 7): the default
# servo and the spring drive side by side over the 72 pairs, 0.5-s
# simulations, one rep. Checks that it finishes, prints both rows with a
# finite cost, and keeps every joint healthy; the numbers mean nothing.
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
out=$("$BIN/ercs-bench-physics" --reps 1 --seconds 0.5 lazy-240/20 spring-240/20 2>&1) || fail "bench failed: $out"
echo "$out"
for v in lazy-240/20 spring-240/20; do
  line=$(grep "^$v " <<<"$out") || fail "no row for $v"
  read -r _ cost ratio _ unhealthy <<<"$line"
  awk -v c="$cost" 'BEGIN { exit !(c > 0 && c < 10) }' || fail "$v: cost '$cost' per evaluation"
  [ "$unhealthy" = 0 ] || fail "$v: $unhealthy unhealthy world(s)"
done
grep -q "invalid" <<<"$out" && fail "an evaluation was invalid"
echo "ok: physics bench small run"
