#!/usr/bin/env bash
# The scene constants' pre-registered calibration (docs/simulation.md,
# "Calibration of the scene constants (pre-registered)"): per GA seed,
# ercs-bench-sensitivity over the weight grid at weighted, the block-scale
# grid at rough and the report's spawn height at every task, each beside
# today's defaults; then tests/bench/scene_calibration.py, which names each
# choice. A choice at an end of its grid grows the grid by one step that way
# and the step is run (up to 4 times per constant).
#
#   tests/bench/scene_calibration.sh OUT_DIR [extra ercs-bench-sensitivity options]
#
# WEIGHTS, BLOCKS, CLEARANCES and SEEDS override the grids and the seeds
# (today's values are the `default` run, not in the grids). Each seed's
# scores are kept in OUT_DIR, so a part already done is not run again.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: $0 OUT_DIR [bench options]}
shift
bin=${ERCS_BIN:-build/bin}
weights=${WEIGHTS:-"2.7 5.4 10.8 43.2 86.4"}
blocks=${BLOCKS:-"1 1.41 2 2.83 5.66 8"}
clearances=${CLEARANCES:-"1.85"}
seeds=${SEEDS:-"2009 2010 2011"}
bench_opts=("$@")
mkdir -p "$out"

# tasks_of PART: the tasks a part runs at (docs/simulation.md, the pre-registration)
tasks_of() {
  case $1 in
    weight) echo weighted ;;
    blocks) echo rough ;;
    clearance) echo level,rotation,slippery,weighted,unlevel,rough ;;
  esac
}
# run_part PART VALUES...: the runs PART-VALUE (the bench key PART = VALUE) at
# the part's tasks for every seed, beside the default (today's values) that
# the bench always runs; a seed's file holds every value asked so far and the
# default once
run_part() {
  local part=$1
  shift
  local seed v f variants
  for seed in $seeds; do
    f="$out/scores-$part-$seed.csv"
    variants=()
    for v in "$@"; do
      if [ ! -s "$f" ] || ! grep -q "^$part-$v," "$f"; then variants+=(--variant "$part-$v:$part=$v"); fi
    done
    if [ -s "$f" ] && [ "${#variants[@]}" -eq 0 ]; then continue; fi
    local start=$SECONDS
    "$bin/ercs-bench-sensitivity" --seed "$seed" --noise-seeds 0 --tasks "$(tasks_of "$part")" "${variants[@]}" \
      --scores "$f.tmp" --motionless "$out/motionless-$part-$seed.tmp" "${bench_opts[@]}" \
      > "$out/bench-$part-$seed.txt" 2>"$out/bench-$part-$seed.err" || {
        tail -5 "$out/bench-$part-$seed.err" >&2; exit 1; }
    # a later grid step adds rows to the seed's file (the default is not run again)
    if [ -s "$f" ]; then tail -n +2 "$f.tmp" | grep -v '^default,' >> "$f" || true; rm "$f.tmp"; else mv "$f.tmp" "$f"; fi
    m="$out/motionless-$part.csv"
    [ -s "$m" ] || head -1 "$out/motionless-$part-$seed.tmp" > "$m"
    tail -n +2 "$out/motionless-$part-$seed.tmp" | while IFS= read -r row; do
      grep -qxF "$row" "$m" || echo "$row" >> "$m"
    done
    rm "$out/motionless-$part-$seed.tmp"
    echo "$part seed $seed (${variants[*]}): $((SECONDS - start)) s" | tee -a "$out/wall-times.txt"
  done
}
analyse() {
  python3 tests/bench/scene_calibration.py --dir "$out" --seeds "$seeds"
}
run_part weight $weights
run_part blocks $blocks
run_part clearance $clearances
for step in 1 2 3 4; do
  analyse > "$out/analysis.txt"
  grow=$(grep -E '^GROW ' "$out/analysis.txt" || true)
  [ -n "$grow" ] || break
  while read -r _ part value; do run_part "$part" "$value"; done <<<"$grow"
done
cat "$out/calibration.md"
