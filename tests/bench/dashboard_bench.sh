#!/usr/bin/env bash
# Dashboard cost (issue 32): the same sweep side by side without and with a
# dashboard polled as its page polls (ercs-query serve, /api/sweeps and
# /api/sweep every second), interleaved, ROUNDS runs each; prints the median
# wall times (master lifetime), their ratio, and the requests served. The
# target: the ratio is below 1.01 (under 1% of the sweep's wall time).
#
#   tests/bench/dashboard_bench.sh [--rounds R] [--population P] [--generations G] [--seconds S]
#
# Defaults: 2 local workers, 5 rounds, snake-1 and starfish-0 on level and
# rotation, population 30, 8 generations, 4 s simulations: about 20 s a run,
# about 4 minutes in all.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
ROUNDS=5
POPULATION=30
GENERATIONS=8
SECONDS_SIM=4
while [ $# -gt 0 ]; do
  case $1 in
    --rounds) ROUNDS=$2; shift 2 ;;
    --population) POPULATION=$2; shift 2 ;;
    --generations) GENERATIONS=$2; shift 2 ;;
    --seconds) SECONDS_SIM=$2; shift 2 ;;
    *) echo "usage: $0 [--rounds R] [--population P] [--generations G] [--seconds S]" >&2; exit 2 ;;
  esac
done
command -v curl >/dev/null || { echo "dashboard_bench.sh: needs curl" >&2; exit 2; }
TMP=$(mktemp -d /tmp/ercs-dashboard-bench.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$TMP"' EXIT
cat >"$TMP/sweep.toml" <<TOML
name = "dash"
seed = 5
morphologies = ["snake-1", "starfish-0"]
tasks = ["level", "rotation"]
replicates = 1

[ga]
population = $POPULATION
generations = $GENERATIONS
elitism = 4

[simulation]
locomotion_seconds = $SECONDS_SIM
rotation_seconds = $SECONDS_SIM
TOML

# poll URL COUNT_FILE: what the page does, every second, until killed
poll() {
  local n=0
  while true; do
    curl -sf "${1}api/sweeps" >/dev/null && curl -sf "${1}api/sweep?name=dash" >/dev/null && n=$((n + 2))
    echo "$n" >"$2"
    sleep 1
  done
}

# run MODE ROUND: prints the master's wall time in ms and the requests served
run() {
  local mode=$1 round=$2 db=$TMP/$1-$2.db started server="" poller=""
  echo 0 >"$TMP/polls"
  started=$(date +%s%N)
  "$BIN/ercs-master" run --sweep "$TMP/sweep.toml" --db "$db" --local-workers 2 >"$TMP/master.log" 2>&1 &
  local master=$!
  if [ "$mode" = polled ]; then
    while [ ! -s "$db" ] && kill -0 "$master" 2>/dev/null; do sleep 0.01; done
    "$BIN/ercs-query" --db "$db" serve --bind 127.0.0.1:0 >"$TMP/serve.log" 2>&1 &
    server=$!
    local url=""
    for _ in $(seq 1 100); do url=$(grep -o "http://[^ ]*/" "$TMP/serve.log" || true); [ -n "$url" ] && break; sleep 0.05; done
    poll "$url" "$TMP/polls" &
    poller=$!
  fi
  wait "$master" || { echo "dashboard_bench.sh: the sweep failed; its log:" >&2; cat "$TMP/master.log" >&2; exit 1; }
  local ms=$((($(date +%s%N) - started) / 1000000))
  [ -z "$poller" ] || { kill "$poller"; wait "$poller" 2>/dev/null || true; }
  [ -z "$server" ] || { kill "$server"; wait "$server" || true; }
  echo "$ms $(cat "$TMP/polls")"
}

median() { sort -n | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
: >"$TMP/plain"
: >"$TMP/polled"
requests=0
for r in $(seq 1 "$ROUNDS"); do
  read -r ms _ < <(run plain "$r")
  echo "$ms" >>"$TMP/plain"
  read -r ms polls < <(run polled "$r")
  echo "$ms" >>"$TMP/polled"
  requests=$((requests + polls))
  echo "round $r: plain $(tail -1 "$TMP/plain") ms, polled $ms ms ($polls requests)"
done
plain=$(median <"$TMP/plain")
polled=$(median <"$TMP/polled")
echo "median wall: plain $plain ms, polled $polled ms; ratio $(awk -v a="$polled" -v b="$plain" 'BEGIN {printf "%.3f", a / b}');" \
  "$requests requests served in $ROUNDS polled runs"
