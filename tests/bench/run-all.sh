#!/usr/bin/env bash
# Runs every benchmark of BENCHMARKS.md, one after the other, each into its own
# folder under OUT with its printed summary in OUT/<name>.txt.
#
#   tests/bench/run-all.sh [--quick] [--out DIR] [--skip paper,...]
#
# Full size takes about 50 minutes on a quiet 2-core machine, most of it the
# paper sweep (~19 min) and 2 x 3 distribution rounds (~8 min, prefetch 0 and
# 1). --quick shrinks every benchmark to validate the
# tools in a few minutes; its numbers are not measurements. ERCS_BIN_DIR picks
# the binaries (default: build/bin); build them first:
#   ninja -C build ercs-master ercs-worker ercs-bench-inprocess ercs-bench-growth ercs-bench-physics
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
QUICK=0
OUT=""
SKIP=""
while [ $# -gt 0 ]; do
  case $1 in
    --quick) QUICK=1; shift ;;
    --out) OUT=$2; shift 2 ;;
    --skip) SKIP=$2; shift 2 ;;
    *) echo "usage: $0 [--quick] [--out DIR] [--skip physics,distribution,distribution-prefetch,latency,latency-1-worker,load,paper,growth,verification]" >&2; exit 2 ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-all.XXXXXX)}
mkdir -p "$OUT"

step() {
  local name=$1; shift
  case ",$SKIP," in *",$name,"*) echo "== $name: skipped"; return ;; esac
  echo "== $name ($(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg))"
  local t0=$SECONDS
  "$@" 2>&1 | tee "$OUT/$name.txt"
  echo "== $name took $((SECONDS - t0)) s"
}

echo "ercs benchmarks -> $OUT ($([ $QUICK = 1 ] && echo quick || echo full size)), $(nproc) cores"
BIN=${ERCS_BIN_DIR:-$HERE/../../build/bin}
if [ $QUICK = 1 ]; then
  step physics "$BIN/ercs-bench-physics" --reps 1 lazy-240/20
  step distribution "$HERE/distribution_bench.sh" "$HERE/quick.toml" "$OUT/distribution"
  step latency "$HERE/latency_bench.sh" --replicates 4 --generations 4 --out "$OUT/latency"
  step load "$HERE/load_bench.sh" --workers 16 --population 40 --generations 3 --bin "${ERCS_BIN_DIR:-$HERE/../../build/bin}"
  step paper "$HERE/paper_bench.sh" --population 6 --generations 2 --seconds 2 --out "$OUT/paper"
  step growth "$HERE/growth_bench.sh" --parts 2,10,50,200 --repetitions 1 --min-time 0.05 \
    --populations "10 20 40" --generations 2 --out "$OUT/growth"
  step verification "$HERE/verification_bench.sh" --rounds 1 --population 10 --generations 3 --out "$OUT/verification"
else
  step physics "$BIN/ercs-bench-physics" --reps 3
  step distribution "$HERE/distribution_bench.sh" --rounds 3 "$HERE/distribution.toml" "$OUT/distribution"
  step distribution-prefetch "$HERE/distribution_bench.sh" --rounds 3 --prefetch 1 "$HERE/distribution.toml" \
    "$OUT/distribution-prefetch"
  step latency "$HERE/latency_bench.sh" --out "$OUT/latency"
  step latency-1-worker "$HERE/latency_bench.sh" --workers 1 --out "$OUT/latency-1-worker"
  step load "$HERE/load_bench.sh" --bin "${ERCS_BIN_DIR:-$HERE/../../build/bin}"
  step paper "$HERE/paper_bench.sh" --out "$OUT/paper"
  step growth "$HERE/growth_bench.sh" --out "$OUT/growth"
  step verification "$HERE/verification_bench.sh" --out "$OUT/verification"
fi
echo "all done: summaries in $OUT/*.txt"
