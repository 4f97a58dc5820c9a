#!/usr/bin/env bash
# ercs-query serve while a real sweep runs (issue 32): the JSON documents
# show the evaluation count grow and a best-so-far curve gain points; headless
# Chromium, opening the page twice, sees the count rise in the rendered page
# and the heat map fill; the server refuses every method but GET, path
# traversal (nothing is served from disk) and oversized requests; after the
# sweep the heat map has every (morphology, task) cell. Chromium's part is
# skipped (with a message) where chromium is missing.
source "$(dirname "$0")/lib.sh"
need_tool curl
SWEEP=$SRC/tests/faults/storm.toml  # about 0.4 s a job: long enough to watch
db=$TMP/live.db
start_sweep "$db" 1
wait_for_evaluations "$db" 1
"$BIN/ercs-query" --db "$db" serve --bind 127.0.0.1:0 >"$TMP/serve.log" 2>&1 &
SERVER=$!
PIDS+=("$SERVER")
for _ in $(seq 1 100); do grep -q "http://" "$TMP/serve.log" && break; sleep 0.1; done
URL=$(grep -o "http://[^ ]*/" "$TMP/serve.log") || fail "serve printed no URL: $(cat "$TMP/serve.log")"

count() { curl -sf "${URL}api/sweeps" | grep -o '"evaluations":[0-9]*' | head -1 | grep -o '[0-9]*$'; }
points() { curl -sf "${URL}api/sweep?name=storm" | grep -o '"curve":\[\[[^]]*\]\(,\[[^]]*\]\)*\]' | head -1 | grep -o '\[' | wc -l; }
first=$(count)
[ -n "$first" ] || fail "/api/sweeps gave no evaluation count"
p1=$(points)
grows() { [ "$(count)" -gt "$first" ]; }
for _ in $(seq 1 600); do grows && break; sleep 0.1; done
grows || fail "the evaluation count stayed at $first"
# a curve gains a point when a generation completes
more_points() { [ "$(points)" -gt "$p1" ]; }
for _ in $(seq 1 1200); do more_points && break; sleep 0.1; done
more_points || fail "no best-so-far curve gained a point (still $p1 brackets)"

# the workers panel: the master records its connections in the ledger
# (schema 8) about once a second; the local worker shows as its own, ready
workers_json() { curl -sf "${URL}api/sweep?name=storm" | python3 -c 'import json, sys; print(json.dumps(json.load(sys.stdin)["workers"]))'; }
live_worker() { workers_json | python3 -c '
import json, sys
w = json.load(sys.stdin)
sys.exit(0 if any(x["own"] and x["state"] == "ready" and x["left_at"] is None and x["threads"] >= 1 for x in w) else 1)'; }
for _ in $(seq 1 100); do live_worker && break; sleep 0.1; done
live_worker || fail "the workers panel shows no connected own worker: $(workers_json)"

code() { curl -s -o /dev/null -w "%{http_code}" "$@"; }
[ "$(code -X POST "${URL}api/sweeps")" = 405 ] || fail "POST was not refused with 405"
[ "$(code -X DELETE "${URL}")" = 405 ] || fail "DELETE was not refused with 405"
[ "$(code --path-as-is "${URL}../../etc/passwd")" = 404 ] || fail "path traversal did not give 404"
[ "$(code "${URL}api/sweep?name=nope")" = 404 ] || fail "an unknown sweep did not give 404"
big=$(head -c 20000 /dev/zero | tr '\0' a)
c=$(code "${URL}?$big"); [ "$c" = 414 ] || fail "a 20 kB URL gave $c, not 414"
c=$(code -H "X-Big: $big" "$URL"); [ "${c:0:1}" = 4 ] || fail "a 20 kB header gave $c, not 4xx"
kill -0 "$SERVER" || fail "the server died on bad requests"

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -n "$browser" ]; then
  dom() {
    local profile
    profile=$(mktemp -d "$TMP/profile.XXXXXX")
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-background-networking \
      --disable-component-update --disable-sync --no-first-run --user-data-dir="$profile" \
      --window-size=1400,1000 --virtual-time-budget=3000 "$@" "$URL" 2>>"$TMP/chromium.log"
  }
  shown() { grep -o 'id="evaluations">[0-9,]* evaluations' "$1" | grep -o '[0-9,]*' | head -1 | tr -d ,; }
  dom --dump-dom >"$TMP/dom1.html"
  a=$(shown "$TMP/dom1.html")
  [ -n "$a" ] || fail "the rendered page shows no evaluation count (dom1.html)"
  # the charts are uPlot canvases; each says what it drew in data-points
  drawn() { grep -o "id=\"$1\"[^>]*data-points=\"[0-9]*\"" "$2" | grep -o 'data-points="[0-9]*"' | grep -o '[0-9]*'; }
  [ "$(drawn curves "$TMP/dom1.html")" -ge 1 ] 2>/dev/null || fail "the rendered page draws no curve point (dom1.html)"
  [ "$(drawn rate "$TMP/dom1.html")" -ge 1 ] 2>/dev/null || fail "the rendered page draws no evaluation-rate bar"
  grep -q 'class="uplot' "$TMP/dom1.html" && grep -q '<canvas' "$TMP/dom1.html" || fail "the page has no uPlot chart"
  sleep 3
  dom --dump-dom >"$TMP/dom2.html"
  b=$(shown "$TMP/dom2.html")
  [ "${b:-0}" -gt "$a" ] || fail "the rendered count did not rise ($a, then ${b:-none})"
  [ "$(grep -o 'class="filled"' "$TMP/dom2.html" | wc -l)" -ge 1 ] || fail "the heat map has no filled cell"
  grep -q 'id="worker-table"' "$TMP/dom2.html" || fail "the page shows no workers table"
  grep -q '<tr class="worker ready">' "$TMP/dom2.html" || fail "the workers table shows no ready worker"
  # comparing studies: a second sweep's heat map beside the first (here the same sweep)
  URL="${URL}#sweep=storm&compare=storm" dom --dump-dom >"$TMP/dom3.html"
  grep -q 'id="heatmap-compare"' "$TMP/dom3.html" || fail "the page did not draw the compared sweep's heat map"
  dom --screenshot="$TMP/dashboard.png" >/dev/null
  [ "$(head -c 8 "$TMP/dashboard.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
    fail "no PNG screenshot"
  echo "chromium: the page showed $a, then $b evaluations; screenshot $(wc -c <"$TMP/dashboard.png") bytes"
else
  echo "note: no chromium on PATH (deploy/install-deps.sh installs it): the browser part was skipped"
fi

# an experiment's best gait, replayed on request into the existing viewer
c=$(curl -s -o "$TMP/gait.html" -w "%{http_code}" "${URL}gait?name=storm&experiment=0")
[ "$c" = 200 ] || fail "/gait gave $c: $(head -c 300 "$TMP/gait.html")"
grep -q 'id="ercs-replay"' "$TMP/gait.html" || fail "/gait is not the replay viewer"
stored=$(grep -o '"stored_fitness":"[^"]*"' "$TMP/gait.html" | grep -o '[-0-9.e+]*"$')
replayed=$(grep -o '"replayed_fitness":"[^"]*"' "$TMP/gait.html" | grep -o '[-0-9.e+]*"$')
[ -n "$stored" ] && [ "$stored" = "$replayed" ] || fail "the gait page's replay: stored $stored, replayed $replayed"
[ "$(code "${URL}viewer.js")" = 200 ] || fail "/viewer.js, which the gait page loads, is missing"
[ "$(code "${URL}gait?name=storm&experiment=99")" = 404 ] || fail "a gait of no experiment did not give 404"

wait_exit_master() { for _ in $(seq 1 3000); do kill -0 "$MASTER" 2>/dev/null || return 0; sleep 0.1; done; return 1; }
wait_exit_master || fail "the sweep did not finish"
cells=$(curl -sf "${URL}api/sweep?name=storm" | grep -o '"normalised":' | wc -l)
[ "$cells" -eq 4 ] || fail "the finished sweep's heat map has $cells cells, expected 4 (2 morphologies x 2 tasks)"
# each cell names the experiment whose gait it links to (one replicate here: its own)
[ "$(curl -sf "${URL}api/sweep?name=storm" | grep -o '"champion":[0-9]*' | sort -u | wc -l)" -eq 4 ] ||
  fail "the heat map's cells do not name 4 distinct champion experiments"
# after the sweep every connection has left, and their accepted results
# are the sweep's evaluations (one worker, nothing reused or verified twice)
evals=$("$BIN/ercs-query" --db "$db" --sweep storm stats --json | grep -o '"evaluations": [0-9]*' | grep -o '[0-9]*$')
workers_json | python3 -c '
import json, sys
w = json.load(sys.stdin)
assert w, "no worker rows"
assert all(x["state"] == "left" and x["left_at"] and x["leases"] == 0 for x in w), w
total = sum(x["results"] for x in w)
assert total >= int(sys.argv[1]) > 0, (total, sys.argv[1])' "$evals" || fail "the finished sweep's workers: $(workers_json)"
"$BIN/ercs-query" --db "$db" --sweep storm workers | grep -q " left " || fail "ercs-query workers shows no worker that left"
kill -TERM "$SERVER"
wait "$SERVER" || fail "serve did not exit 0 on SIGTERM"
echo "ok: the dashboard followed the live sweep ($first, then more evaluations; curves grew) and refused bad requests"
