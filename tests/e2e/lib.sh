# Helpers for end-to-end tests: real ercs-master and ercs-worker processes on
# loopback, a fresh temporary folder per test, cleanup even on failure. On top
# of tests/lib.sh (fail, skip, need_root, need_tool, free_port).
source "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
TMP=$(mktemp -d /tmp/ercs-e2e.XXXXXX)
PIDS=()
# cleanup [RC]: the exit trap; RC defaults to the exit status.
cleanup() {
  local rc=${1:-$?}
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then  # 77: skipped
    echo "--- test failed (rc=$rc); logs in $TMP:"
    for f in "$TMP"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
  else
    rm -rf "$TMP"
  fi
}
trap cleanup EXIT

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

# stat DB NAME: one counter of `ercs-query --json stats` (no python3: loops
# call it often, and an interpreter start can take seconds on a loaded machine).
stat() {
  local v
  v=$("$BIN/ercs-query" --db "$1" --json stats | grep -o "\"$2\": *-\{0,1\}[0-9]*" | grep -o -- '-\{0,1\}[0-9]*$') || true
  [ -n "$v" ] || fail "ercs-query stats of $1 has no counter '$2'"
  echo "$v"
}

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
need_tool sqlite3
