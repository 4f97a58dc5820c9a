#!/usr/bin/env bash
# A master and two workers on three "hosts" (network namespaces joined by a
# bridge), talking CURVE over tcp://10.X.0.1: the sweep's export equals a
# single-host run of the same sweep; a worker whose key is not allowed, and a
# worker without keys, are refused (the master logs them) while the sweep
# completes; no secret reaches a log or the database.
#
# Needs root (ip netns). Exit 77 (skipped) when not root.
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
SWEEP=${SWEEP:-$SRC/tests/e2e/tiny.toml}

need_root "network namespaces"
need_tool ip iproute2

TMP=$(mktemp -d /tmp/ercs-multihost.XXXXXX)
SUFFIX=$(od -An -N3 -tx1 /dev/urandom | tr -d ' \n')
NET=10.$((100 + RANDOM % 150))
NS_M=ercs-m-$SUFFIX NS_W1=ercs-w1-$SUFFIX NS_W2=ercs-w2-$SUFFIX
PIDS=()

cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do { kill -9 "$p" && wait "$p"; } 2>/dev/null || true; done
  # anything still running in our namespaces was started by this test
  for ns in "$NS_M" "$NS_W1" "$NS_W2"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$p" 2>/dev/null || true; done
  done
  for ns in "$NS_M" "$NS_W1" "$NS_W2"; do ip netns del "$ns" 2>/dev/null || true; done
  if [ $rc -ne 0 ] || [ -n "${ERCS_KEEP_LOGS:-}" ]; then
    echo "--- rc=$rc; logs kept in $TMP:"
    for f in "$TMP"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
  else
    rm -rf "$TMP"
  fi
}
trap cleanup EXIT

wait_for_line() {  # FILE TEXT SECONDS
  for _ in $(seq 1 $(($3 * 10))); do grep -qF -- "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  fail "no line '$2' in $1 after $3 s"
}
pub() { grep -v '^#' "$1" | head -1; }

# --- three hosts: a bridge in the master's namespace, a veth to each worker --
for ns in "$NS_M" "$NS_W1" "$NS_W2"; do
  ip netns add "$ns"
  ip -n "$ns" link set lo up
done
ip -n "$NS_M" link add br0 type bridge
ip -n "$NS_M" addr add "$NET.0.1/24" dev br0
ip -n "$NS_M" link set br0 up
n=2
for ns in "$NS_W1" "$NS_W2"; do
  ip link add "to-w$n" netns "$NS_M" type veth peer name eth0 netns "$ns"
  ip -n "$NS_M" link set "to-w$n" master br0 up
  ip -n "$ns" addr add "$NET.0.$n/24" dev eth0
  ip -n "$ns" link set eth0 up
  n=$((n + 1))
done
MASTER_EP=tcp://$NET.0.1:5555
# reachable: a TCP connect to a closed port is refused (not timed out)
reachable() {
  ip netns exec "$1" python3 -c '
import socket, sys
s = socket.socket(); s.settimeout(2)
try: s.connect((sys.argv[1], 5555))
except ConnectionRefusedError: sys.exit(0)
except OSError: sys.exit(1)' "$2"
}
for ns in "$NS_W1" "$NS_W2"; do
  ok=0
  for _ in $(seq 1 20); do reachable "$ns" "$NET.0.1" && { ok=1; break; }; sleep 0.2; done
  [ $ok -eq 1 ] || fail "$ns cannot reach the master host $NET.0.1"
done

# --- keys: the master's, one per worker, and one nobody allowed -------------
umask 077
mkdir "$TMP/keys" "$TMP/allow"
for k in master w1 w2 intruder; do "$BIN/ercs-master" keygen --out "$TMP/keys/$k" >/dev/null; done
[ "$(stat -c %a "$TMP/keys/w1.key")" = 600 ] || fail "keygen's secret key is not mode 0600"
cp "$TMP/keys/w1.pub" "$TMP/keys/w2.pub" "$TMP/allow/"

# --- the reference: one host, loopback, one local worker --------------------
ref_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/reference.db" --local-workers 1 \
  --bind "tcp://127.0.0.1:$ref_port" >"$TMP/reference.log" 2>&1 || fail "the single-host reference run failed"
"$BIN/ercs-query" --db "$TMP/reference.db" export --csv >"$TMP/reference.csv"
[ "$(wc -l <"$TMP/reference.csv")" -gt 10 ] || fail "the reference export is suspiciously short"

# --- a plain master on the network address is refused ------------------------
set +e
ip netns exec "$NS_M" "$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/plain.db" --bind "$MASTER_EP" >"$TMP/plain-master.log" 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || fail "a plain master on $MASTER_EP exited $rc, expected 2"
grep -qF "binding $MASTER_EP needs --curve-secret-key and --curve-allow" "$TMP/plain-master.log" ||
  fail "no clear refusal: $(cat "$TMP/plain-master.log")"

# --- the multi-host run -------------------------------------------------------
ip netns exec "$NS_M" "$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/multihost.db" --bind "$MASTER_EP" \
  --curve-secret-key "$TMP/keys/master.key" --curve-allow "$TMP/allow" >"$TMP/master.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
wait_for_line "$TMP/master.log" "listening on $MASTER_EP" 30

# the unwanted first: neither may take part
ip netns exec "$NS_W1" "$BIN/ercs-worker" serve --connect "$MASTER_EP" --curve-server-key "$TMP/keys/master.pub" \
  --curve-secret-key "$TMP/keys/intruder.key" >"$TMP/intruder.log" 2>&1 &
PIDS+=($!)
ip netns exec "$NS_W2" "$BIN/ercs-worker" serve --connect "$MASTER_EP" >"$TMP/plainworker.log" 2>&1 &
PIDS+=($!)
wait_for_line "$TMP/master.log" "refused CURVE key $(pub "$TMP/keys/intruder.pub") from $NET.0.2: key not in the allow-list" 30
wait_for_line "$TMP/master.log" "refused a connection on" 30
wait_for_line "$TMP/intruder.log" "the master refused this worker's CURVE key" 30

n=1
for ns in "$NS_W1" "$NS_W2"; do
  ip netns exec "$ns" "$BIN/ercs-worker" serve --connect "$MASTER_EP" --curve-server-key "$TMP/keys/master.pub" \
    --curve-secret-key "$TMP/keys/w$n.key" >"$TMP/worker$n.log" 2>&1 &
  PIDS+=($!)
  n=$((n + 1))
done

# the sweep finishes (bounded: a hung run fails instead of eating the timeout)
for _ in $(seq 1 6000); do kill -0 "$MASTER" 2>/dev/null || break; sleep 0.1; done
kill -0 "$MASTER" 2>/dev/null && fail "the multi-host sweep did not finish within 600 s"
set +e
wait "$MASTER"
rc=$?
set -e
[ $rc -eq 0 ] || fail "the multi-host master exited $rc"
grep -qF "sweep 'tiny' finished" "$TMP/master.log" || fail "the master did not report the sweep finished"

# both allowed workers joined with their keys; the refused ones never did
for k in w1 w2; do
  grep -qF "key $(pub "$TMP/keys/$k.pub"))" "$TMP/master.log" || fail "worker $k never joined"
done
grep -F "joined" "$TMP/master.log" | grep -qF "$(pub "$TMP/keys/intruder.pub")" && fail "the intruder joined"
[ "$(grep -c "joined" "$TMP/master.log")" -eq 2 ] || fail "expected exactly 2 workers to join: $(grep joined "$TMP/master.log")"

# the same results as on one host
"$BIN/ercs-query" --db "$TMP/multihost.db" export --csv >"$TMP/multihost.csv"
cmp "$TMP/reference.csv" "$TMP/multihost.csv" || fail "the multi-host export differs from the single-host one"

# no secret key in any log or database file
python3 - "$TMP" <<'EOF' || fail "a secret key was found in a log or database"
import glob, sys
tmp = sys.argv[1]
secrets = [next(l for l in open(f).read().splitlines() if l and not l.startswith('#'))
           for f in glob.glob(tmp + '/keys/*.key')]
for f in glob.glob(tmp + '/*.log') + glob.glob(tmp + '/*.db*'):
    data = open(f, 'rb').read()
    for s in secrets:
        if s.encode() in data:
            print('secret key found in', f); sys.exit(1)
EOF

echo "ok: multi-host CURVE sweep equals the single-host run ($(wc -l <"$TMP/reference.csv") lines); intruder and plain worker refused"
