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

# poll URL COUNT_FILE: what the page does (both documents every second, on
# one kept-alive connection, as a browser would), until killed; one
# interpreter, so that the poller itself costs little (a curl process per
# request cost more CPU than the server it polled)
poll() {
  # exec: the background job's pid is the interpreter's, so that killing it
  # stops the polling (a subshell's kill would leave python polling on)
  exec python3 - "$1" "$2" <<'PY'
import http.client, sys, time, urllib.parse
url, out = urllib.parse.urlparse(sys.argv[1]), sys.argv[2]
conn, n = http.client.HTTPConnection(url.hostname, url.port, timeout=10), 0
while True:
    for path in ("/api/sweeps", "/api/sweep?name=dash"):
        try:
            conn.request("GET", path)
            r = conn.getresponse()
            r.read()
            n += r.status == 200
        except (http.client.HTTPException, OSError):  # the server closed a kept-alive connection
            conn.close()
            conn = http.client.HTTPConnection(url.hostname, url.port, timeout=10)
    with open(out, "w") as f:
        f.write(str(n))
    time.sleep(1)
PY
}

# run MODE ROUND: prints the master's wall time in ms and the requests served
run() {
  local mode=$1 round=$2 db=$TMP/$1-$2.db started server="" poller=""
  echo 0 >"$TMP/polls"
  started=$(date +%s%N)
  "$BIN/ercs-master" run --sweep "$TMP/sweep.toml" --db "$db" --local-workers 2 >"$TMP/master.log" 2>&1 &
  local master=$!
  if [ "$mode" = polled ]; then
    # the ledger readable (schema made, the sweep stored): a file that merely
    # exists may still be mid-migration, and the server would refuse it
    until "$BIN/ercs-query" --db "$db" sweeps >/dev/null 2>&1 || ! kill -0 "$master" 2>/dev/null; do sleep 0.02; done
    "$BIN/ercs-query" --db "$db" serve --bind 127.0.0.1:0 >"$TMP/serve.log" 2>&1 &
    server=$!
    local url=""
    for _ in $(seq 1 600); do
      url=$(grep -o "http://[^ ]*/" "$TMP/serve.log" || true)
      [ -n "$url" ] && break
      kill -0 "$server" 2>/dev/null || break  # it ended: its log says why
      sleep 0.05
    done
    [ -n "$url" ] || { echo "dashboard_bench.sh: serve printed no URL: $(cat "$TMP/serve.log")" >&2; exit 1; }
    poll "$url" "$TMP/polls" &
    poller=$!
  fi
  wait "$master" || { echo "dashboard_bench.sh: the sweep failed; its log:" >&2; cat "$TMP/master.log" >&2; exit 1; }
  local ms=$((($(date +%s%N) - started) / 1000000))
  [ -z "$poller" ] || { kill "$poller" 2>/dev/null || true; wait "$poller" 2>/dev/null || true; }
  local cpu_ms=0
  if [ -n "$server" ]; then
    # the server's own CPU time (utime + stime, clock ticks), before it stops
    cpu_ms=$(awk -v hz="$(getconf CLK_TCK)" '{print int(($14 + $15) * 1000 / hz)}' "/proc/$server/stat")
    kill "$server"
    wait "$server" || true
  fi
  echo "$ms $(cat "$TMP/polls") $cpu_ms"
}

median() { sort -n | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
: >"$TMP/plain"
: >"$TMP/polled"
requests=0
server_cpu=0
polled_wall=0
for r in $(seq 1 "$ROUNDS"); do
  read -r ms _ _ < <(run plain "$r")
  echo "$ms" >>"$TMP/plain"
  read -r ms polls cpu < <(run polled "$r")
  echo "$ms" >>"$TMP/polled"
  requests=$((requests + polls))
  server_cpu=$((server_cpu + cpu))
  polled_wall=$((polled_wall + ms))
  echo "round $r: plain $(tail -1 "$TMP/plain") ms, polled $ms ms ($polls requests, server CPU $cpu ms)"
done
plain=$(median <"$TMP/plain")
polled=$(median <"$TMP/polled")
echo "median wall: plain $plain ms, polled $polled ms; ratio $(awk -v a="$polled" -v b="$plain" 'BEGIN {printf "%.3f", a / b}');" \
  "$requests requests served in $ROUNDS polled runs"
echo "server CPU: $server_cpu ms over $polled_wall ms of polled sweeps on $(nproc) cores:" \
  "$(awk -v c="$server_cpu" -v w="$polled_wall" -v n="$(nproc)" 'BEGIN {printf "%.2f", 100 * c / (w * n)}')% of the machine"
