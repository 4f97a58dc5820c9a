#!/usr/bin/env bash
# Verification cost on the paper sweep (issue 19's target: the wall time
# grows by at most the fraction plus 1%): deploy/sweeps/paper.toml with
# [verification] fraction = 0 (only the champions are checked) and as it is
# (the default 0.02), run at the same time, two local workers each (a result
# is verified on another worker than the one that produced it, so one worker
# could verify nothing: every check would be recorded as unverified), so that
# the load of a shared machine falls on both alike. Prints each run's wall
# time (master lifetime), CPU time (master and its workers), evaluations
# (first runs) and verification runs, and the ratios.
#
#   tests/bench/verification_paper.sh [--out DIR] [--policy]
#
# --policy: the trust policy of issue 29 side by side with the policy before
# it instead: the first run keeps fraction 0.02 but without the checks the
# policy added (best_before_breeding = false, newcomer_results = 0; the
# master's own workers are exempt from newcomer checks anyway), the second
# is the default.
#
# About 85 minutes on 2 idle cores at 240 Hz (two 22,800-evaluation sweeps,
# four workers on two cores). Databases and logs go to DIR (default a new /tmp folder).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
OUT=""
POLICY=0
while [ $# -gt 0 ]; do
  case $1 in
    --out) OUT=$2; shift 2 ;;
    --policy) POLICY=1; shift ;;
    *) echo "usage: $0 [--out DIR] [--policy]" >&2; exit 2 ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-verification-paper.XXXXXX)}
mkdir -p "$OUT"
SRC=$ROOT/deploy/sweeps/paper.toml
grep -q '^\[verification\]' "$SRC" && { echo "$SRC has a [verification] section already" >&2; exit 1; }
cp "$SRC" "$OUT/default.toml"
if [ "$POLICY" = 1 ]; then
  { cat "$SRC"; printf '\n[verification]\nbest_before_breeding = false\nnewcomer_results = 0\n'; } >"$OUT/none.toml"
else
  { cat "$SRC"; printf '\n[verification]\nfraction = 0\n'; } >"$OUT/none.toml"
fi

run() {  # NAME PORT: one sweep, its times into NAME.time
  rm -f "$OUT/$1.db" "$OUT/$1.db-wal" "$OUT/$1.db-shm"
  /usr/bin/time -f "%e %U %S" -o "$OUT/$1.time" "$BIN/ercs-master" run --sweep "$OUT/$1.toml" --db "$OUT/$1.db" \
    --local-workers 2 --bind "tcp://127.0.0.1:$2" >"$OUT/$1.log" 2>&1
}
echo "verification_paper: started $(date -u '+%F %T') UTC, $(nproc) cores; out $OUT"
run none 47811 &
a=$!
run default 47812 &
b=$!
wait "$a" || { echo "fraction 0 run failed: $OUT/none.log" >&2; exit 1; }
wait "$b" || { echo "default run failed: $OUT/default.log" >&2; exit 1; }

stat() { "$BIN/ercs-query" --db "$OUT/$1.db" --json stats | python3 -c "import json,sys; print(json.load(sys.stdin).get('$2', 0))"; }
cmp <("$BIN/ercs-query" --db "$OUT/none.db" export --csv) <("$BIN/ercs-query" --db "$OUT/default.db" export --csv) ||
  { echo "the two exports differ: verification changed a result" >&2; exit 1; }
[ "$(stat default unverified)" -eq 0 ] && [ "$(stat none unverified)" -eq 0 ] ||
  { echo "checks went unverified (no other worker to run them on): nothing measured" >&2; exit 1; }
[ "$(stat default verified)" -gt "$(stat none verified)" ] ||
  { echo "the default verified no more than the other run: nothing measured" >&2; exit 1; }
python3 - "$OUT" "$POLICY" "$(stat none evaluations)" "$(stat default evaluations)" \
  "$(stat none verified)" "$(stat default verified)" <<'PY'
import sys
out, policy, ev0, ev1, vr0, vr1 = sys.argv[1], sys.argv[2] == "1", *map(int, sys.argv[3:])
def t(name):
    wall, user, sys_ = map(float, open(f"{out}/{name}.time").read().split())
    return wall, user + sys_
w0, c0 = t("none"); w1, c1 = t("default")
arms = ("0.02, before the trust policy", "0.02, the trust policy (default)") if policy else ("0", "0.02 (default)")
print("| fraction | wall s | CPU s | evaluations (first runs) | verification runs |")
print("|---|---|---|---|---|")
print(f"| {arms[0]} | {w0:.1f} | {c0:.1f} | {ev0} | {vr0} |")
print(f"| {arms[1]} | {w1:.1f} | {c1:.1f} | {ev1} | {vr1} |")
print(f"wall ratio {w1 / w0:.4f}, CPU ratio {c1 / c0:.4f}, simulations ratio {(ev1 + vr1) / (ev0 + vr0):.4f} "
      f"(target: wall ratio <= 1.03); exports identical")
PY
