#!/usr/bin/env bash
# The replay page in headless Chromium, opened from file:// with networking
# off: the page must load everything inline, set document.title to "ready"
# (not "error: ..."), log no console errors, and draw a scene (the screenshot
# is not a blank canvas). Installs Debian's chromium when it is missing;
# exits 77 (ctest: skipped) when it cannot.
set -euo pipefail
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
fail() { echo "FAIL: $*" >&2; exit 1; }

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo -n"
  echo "installing Debian's chromium"
  if ! { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
         --no-install-recommends chromium; } >"$TMP/apt.log" 2>&1; then
    tail -5 "$TMP/apt.log"
    echo "SKIP: chromium is not installed and could not be installed"
    exit 77
  fi
  browser=$(command -v chromium)
fi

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

check_page() {
  local name=$1 db=$2 experiment=$3
  "$BIN/ercs-worker" replay --db "$DBS/$db.db" --experiment "$experiment" --out "$TMP/$name" \
    >"$TMP/$name.replay.log" 2>&1 || { cat "$TMP/$name.replay.log"; fail "$name: replay failed"; }
  local url="file://$TMP/$name.html"

  run_browser --dump-dom "$url" >"$TMP/$name.dom" 2>"$TMP/$name.dom.err" || true
  local title
  title=$(python3 -c 'import re,sys; m=re.search(r"<title>(.*?)</title>", open(sys.argv[1]).read(), re.S); print(m.group(1) if m else "(no title)")' "$TMP/$name.dom")
  [ "$title" = "ready" ] || { tail -20 "$TMP/$name.dom.err"; fail "$name: page title is '$title', expected 'ready'"; }

  run_browser --screenshot="$TMP/$name.png" "$url" >/dev/null 2>"$TMP/$name.shot.err" || true
  [ -s "$TMP/$name.png" ] || { tail -20 "$TMP/$name.shot.err"; fail "$name: no screenshot"; }
  python3 "$HERE/png_check.py" "$TMP/$name.png" || fail "$name: the screenshot is a blank canvas"

  # console messages other than the software renderer's performance notes
  local errors
  errors=$(cat "$TMP/$name.dom.err" "$TMP/$name.shot.err" | grep 'CONSOLE' | grep -v 'GL Driver Message' |
           grep -i -E 'error|uncaught|failed|warn|deprecated' || true)
  [ -z "$errors" ] || { echo "$errors"; fail "$name: console errors"; }
  # nothing was fetched from the network
  if grep -E 'https?://' "$TMP/$name.dom.err" "$TMP/$name.shot.err" | grep -i -E 'net::|request|fetch'; then
    fail "$name: the page tried to fetch something"
  fi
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
