#!/usr/bin/env bash
# The replay page in headless Chromium, opened from file:// with networking
# off: the page must load everything inline, set document.title to "ready"
# (not "error: ..."), log no console errors, and draw a scene (the screenshot
# is not a blank canvas). Then `ercs-query report`: its page loads without
# console errors, every file it links or shows exists (relative paths only),
# and a gait it links (a page sharing gaits/viewer.js) passes the replay
# page's checks.
# Skipped (exit 77) when chromium is missing: the headless browser is an
# optional part of a test machine (deploy/install-deps.sh installs it).
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
HERE=$SRC/tests/replay
TMP=$(mktemp -d /tmp/ercs-browser.XXXXXX)
cleanup() {
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    echo "--- test failed (rc=$rc); files in $TMP"
  else
    rm -rf "$TMP"
  fi
}
trap cleanup EXIT

browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || skip "no chromium on PATH (Debian package chromium; deploy/install-deps.sh installs it)"

DBS=${ERCS_REPLAY_DB_DIR:-}
if [ -z "$DBS" ] || [ ! -f "$DBS/tiny.db" ] || [ ! -f "$DBS/scenes.db" ]; then
  DBS=$TMP/dbs
  bash "$HERE/make_dbs.sh" "$DBS" >/dev/null
fi

# chromium FLAGS... URL: headless, no network, software WebGL, fresh profile
run_browser() {
  local profile
  profile=$(mktemp -d "$TMP/profile.XXXXXX")
  timeout 180 "$browser" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run \
    --user-data-dir="$profile" --enable-logging=stderr --v=0 --window-size=800,600 \
    --virtual-time-budget=5000 "$@"
}

# console messages other than the software renderer's performance notes
console_errors() {
  cat "$@" | grep 'CONSOLE' | grep -v 'GL Driver Message' | grep -i -E 'error|uncaught|failed|warn|deprecated' || true
}

page_title() {
  python3 -c 'import re,sys; m=re.search(r"<title>(.*?)</title>", open(sys.argv[1]).read(), re.S); print(m.group(1) if m else "(no title)")' "$1"
}

# check_url NAME FILE: FILE is a viewer page; it must draw the replay
check_url() {
  local name=$1 url="file://$2"
  run_browser --dump-dom "$url" >"$TMP/$name.dom" 2>"$TMP/$name.dom.err" || true
  local title
  title=$(page_title "$TMP/$name.dom")
  [ "$title" = "ready" ] || { tail -20 "$TMP/$name.dom.err"; fail "$name: page title is '$title', expected 'ready'"; }

  run_browser --screenshot="$TMP/$name.png" "$url" >/dev/null 2>"$TMP/$name.shot.err" || true
  [ -s "$TMP/$name.png" ] || { tail -20 "$TMP/$name.shot.err"; fail "$name: no screenshot"; }
  python3 "$HERE/png_check.py" "$TMP/$name.png" || fail "$name: the screenshot is a blank canvas"

  local errors
  errors=$(console_errors "$TMP/$name.dom.err" "$TMP/$name.shot.err")
  [ -z "$errors" ] || { echo "$errors"; fail "$name: console errors"; }
  # nothing was fetched from the network
  if grep -E 'https?://' "$TMP/$name.dom.err" "$TMP/$name.shot.err" | grep -i -E 'net::|request|fetch'; then
    fail "$name: the page tried to fetch something"
  fi
}

check_page() {
  local name=$1 db=$2 experiment=$3
  "$BIN/ercs-worker" replay --db "$DBS/$db.db" --experiment "$experiment" --out "$TMP/$name" \
    >"$TMP/$name.replay.log" 2>&1 || { cat "$TMP/$name.replay.log"; fail "$name: replay failed"; }
  check_url "$name" "$TMP/$name.html"
  echo "ok: $name ($db experiment $experiment)"
}

check_page level tiny 0
check_page weighted scenes 0
check_page unlevel scenes 1

# a page whose data is broken reports it in the title instead of drawing nothing quietly
sed 's/"glb":"[A-Za-z0-9+\/]/"glb":"!/' "$TMP/level.html" >"$TMP/broken.html"
run_browser --dump-dom "file://$TMP/broken.html" >"$TMP/broken.dom" 2>/dev/null || true
grep -q '<title>error: ' "$TMP/broken.dom" || fail "a broken page does not report an error in its title"
echo "ok: broken page reports '$(grep -o '<title>[^<]*' "$TMP/broken.dom" | cut -c8-)'"

# the report, and the first gait it links
"$BIN/ercs-query" --db "$DBS/tiny.db" report --out "$TMP/report" --jobs 2 >"$TMP/report.log" 2>&1 ||
  { cat "$TMP/report.log"; fail "report: ercs-query report failed"; }
run_browser --dump-dom "file://$TMP/report/index.html" >"$TMP/report.dom" 2>"$TMP/report.dom.err" || true
title=$(page_title "$TMP/report.dom")
[ "$title" = "ERCS results: sweep tiny" ] || { tail -20 "$TMP/report.dom.err"; fail "report: page title is '$title'"; }
errors=$(console_errors "$TMP/report.dom.err")
[ -z "$errors" ] || { echo "$errors"; fail "report: console errors"; }
# every href and src is a relative path to a file of the report, or an
# anchor of the page
python3 - "$TMP/report" <<'PY' || fail "report: broken links"
import os, re, sys
root = sys.argv[1]
page = open(os.path.join(root, "index.html")).read()
links = re.findall(r'(?:href|src)="([^"]*)"', page)
ids = set(re.findall(r' id="([^"]*)"', page))
def broken(l):
    if l.startswith("#"):  # a link within the page: its target must exist
        return l[1:] not in ids
    return re.match(r"[a-z]+:", l) or l.startswith("/") or not os.path.isfile(os.path.join(root, l))
bad = [l for l in links if broken(l)]
print(f"report: {len(links)} links, {len(bad)} broken or not relative: {bad[:5]}")
sys.exit(1 if bad or not links else 0)
PY
gait=$(grep -o 'href="gaits/experiment-[0-9]*\.html"' "$TMP/report/index.html" | head -1 | cut -d'"' -f2)
[ -n "$gait" ] || fail "report: the page links no gait"
[ "$(grep -o 'href="gaits/experiment-[0-9]*\.html"' "$TMP/report/index.html" | sort -u | wc -l)" -eq 4 ] ||
  fail "report: expected a gait link per experiment (4)"
check_url report-gait "$TMP/report/$gait"
echo "ok: report and its gait $gait"

# a gait page without its viewer.js says so in its title
mkdir "$TMP/lonely" && cp "$TMP/report/$gait" "$TMP/lonely/"
run_browser --dump-dom "file://$TMP/lonely/$(basename "$gait")" >"$TMP/lonely.dom" 2>/dev/null || true
[ "$(page_title "$TMP/lonely.dom")" = "error: cannot load the viewer script" ] ||
  fail "a gait page without viewer.js does not report it (title '$(page_title "$TMP/lonely.dom")')"
echo "ok: a gait page without viewer.js reports it"
