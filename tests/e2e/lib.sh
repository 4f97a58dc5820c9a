# Helpers for end-to-end tests: real ercs-master and ercs-worker processes on
# loopback, a fresh temporary folder per test, cleanup even on failure.
set -euo pipefail
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
TMP=$(mktemp -d /tmp/ercs-e2e.XXXXXX)
PIDS=()
cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  if [ $rc -ne 0 ]; then
    echo "--- test failed (rc=$rc); logs in $TMP:"
    for f in "$TMP"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
  else
    rm -rf "$TMP"
  fi
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# A free TCP port on loopback.
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

# run_sweep DB WORKERS [extra master args...]: runs to the end, returns its status.
run_sweep() {
  local db=$1 workers=$2; shift 2
  "$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --local-workers "$workers" \
    --bind "tcp://127.0.0.1:$(free_port)" "$@" >>"$TMP/master.log" 2>&1
}

# start_sweep DB WORKERS: starts the master in the background; sets MASTER
# (its pid) and PORT.
start_sweep() {
  local db=$1 workers=$2; shift 2
  PORT=$(free_port)
  "$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --local-workers "$workers" \
    --bind "tcp://127.0.0.1:$PORT" "$@" >>"$TMP/master.log" 2>&1 &
  MASTER=$!
  PIDS+=("$MASTER")
}

# Pids of the local workers of the master started last.
worker_pids() { pgrep -P "$MASTER" -f "ercs-worker serve" || true; }

export_csv() { "$BIN/ercs-query" --db "$1" export --csv; }

# stat DB NAME: one counter of `ercs-query stats --json`.
stat() { "$BIN/ercs-query" --db "$1" --json stats | python3 -c "import json,sys; print(json.load(sys.stdin)['$2'])"; }

# Waits until at least N evaluations are committed in DB (or fails after 120 s).
wait_for_evaluations() {
  local db=$1 n=$2
  for _ in $(seq 1 1200); do
    if [ -f "$db" ]; then
      local have
      have=$(sqlite3 -readonly "$db" "SELECT count(*) FROM evaluations" 2>/dev/null || echo 0)
      [ "${have:-0}" -ge "$n" ] && return 0
    fi
    sleep 0.05
  done
  fail "timed out waiting for $n evaluations in $db"
}

# The reference: a fault-free run with one worker, exported once per test run.
reference_export() {
  run_sweep "$TMP/reference.db" 1 || fail "reference run failed"
  export_csv "$TMP/reference.db" >"$TMP/reference.csv"
}

SWEEP=${SWEEP:-$SRC/tests/e2e/tiny.toml}
