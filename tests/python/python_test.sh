#!/usr/bin/env bash
# python/ercs and examples/: `import ercs` works after the README's set-up
# (deploy/install-deps.sh puts python/ on the interpreter's path), the
# package's behaviour (test_ercs.py, unittest) against a ledger made by a
# real sweep, and every script in examples/ run as examples/README.md shows.
source "$(dirname "$0")/../e2e/lib.sh"
# Debian's interpreter, for which python3-pandas is built (another python3
# may come first on PATH: pyenv, a venv)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=$(command -v python3)
"$PY" -c 'import pandas' 2>/dev/null || fail "python3-pandas is missing for $PY: run deploy/install-deps.sh"
# after the set-up, from anywhere, without PYTHONPATH
(cd /tmp && env -u PYTHONPATH "$PY" -c 'import ercs, os; print(os.path.dirname(ercs.__file__))') >"$TMP/where" 2>&1 ||
  fail "import ercs failed without PYTHONPATH (run deploy/install-deps.sh): $(cat "$TMP/where")"
[ "$(cat "$TMP/where")" = "$SRC/python/ercs" ] ||
  echo "note: import ercs finds $(cat "$TMP/where"), not this checkout's $SRC/python/ercs; testing this checkout's"
export PYTHONPATH=$SRC/python

db=$TMP/tiny.db
"$PY" "$SRC/examples/run_sweep.py" "$SRC/tests/e2e/tiny.toml" "$db" >"$TMP/run.log" 2>&1 ||
  fail "examples/run_sweep.py failed: $(tail -5 "$TMP/run.log")"
grep -q "snake-1" "$TMP/run.log" || fail "run_sweep.py printed no best: $(cat "$TMP/run.log")"
out=$(cd /tmp && "$PY" -c "import ercs; print(ercs.open('$db').best())") || fail "the README's one-liner failed"
echo "$out" | grep -q "starfish-0" || fail "ercs.open(db).best() printed no table: $out"

"$PY" "$SRC/examples/query.py" "$db" >"$TMP/query.log" 2>&1 || fail "query.py failed: $(cat "$TMP/query.log")"
grep -q "tiny: 4 experiments" "$TMP/query.log" || fail "query.py: $(cat "$TMP/query.log")"
"$PY" "$SRC/examples/plot_curves.py" "$db" tiny "$TMP/curves.svg" >"$TMP/plot.log" 2>&1 ||
  fail "plot_curves.py failed: $(cat "$TMP/plot.log")"
[ "$(grep -c "<polyline" "$TMP/curves.svg")" -eq 4 ] || fail "plot_curves.py drew $(grep -c "<polyline" "$TMP/curves.svg") curves, expected 4"
"$PY" "$SRC/examples/replay_champion.py" "$db" tiny "$TMP/gaits" >"$TMP/replay.log" 2>&1 ||
  fail "replay_champion.py: a champion did not replay bit for bit: $(cat "$TMP/replay.log")"
[ "$(grep -c "same bits" "$TMP/replay.log")" -eq 4 ] || fail "replay_champion.py: $(cat "$TMP/replay.log")"
[ "$(ls "$TMP/gaits"/*.html | wc -l)" -eq 4 ] || fail "replay_champion.py wrote $(ls "$TMP/gaits"/*.html | wc -l) viewer pages, expected 4"
"$PY" "$SRC/examples/compare_sweeps.py" "$db" tiny "$db" tiny >"$TMP/compare.log" 2>&1 ||
  fail "compare_sweeps.py failed: $(cat "$TMP/compare.log")"
grep -q "0.0000" "$TMP/compare.log" || fail "compare_sweeps.py: a sweep against itself: $(cat "$TMP/compare.log")"

ERCS_TEST_DB=$db "$PY" "$SRC/tests/python/test_ercs.py" -v >"$TMP/unittest.log" 2>&1 ||
  { cat "$TMP/unittest.log"; fail "tests/python/test_ercs.py failed"; }
tail -3 "$TMP/unittest.log"
echo "ok: import ercs after the set-up; the package's tests and 5 examples pass on a real ledger"
