#!/usr/bin/env bash
# Smoke test of ercs-bench-fidelity (label `bench`, seconds): bad arguments
# are refused with the argument named; the default compared with itself as the
# reference ranks every chromosome the same (rho 1, nothing invalid), and a
# real variant gives a correlation in [-1, 1] and a CSV row per pair and pooled.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
B="$BIN/ercs-bench-fidelity"
expect_refusal() {  # WORD ARGS...: exit status 2 and WORD in the message
  local word=$1; shift
  "$B" "$@" >/dev/null 2>"$TMP/err" && fail "$* was accepted"
  [ $? = 2 ] || fail "$* exited with $? (expected 2)"
  grep -q -- "$word" "$TMP/err" || fail "$*: the error does not name $word: $(cat "$TMP/err")"
}
expect_refusal --n --n 2
expect_refusal --n --n ten
expect_refusal --pairs --pairs snake-9:level
expect_refusal walk --pairs snake-0:walk
expect_refusal "not a multiple" --variant odd:hz=100
expect_refusal foo --variant x:foo=1
expect_refusal --bogus --bogus 1
"$B" --help | grep -q -- "--reference" || fail "--help does not describe --reference"

"$B" --n 4 --seconds 1 --pairs snake-0:level,starfish-0:rotation --reference ref:default \
  --variant default --variant 120/10 --csv "$TMP/f.csv" >"$TMP/f.md" 2>"$TMP/f.log" ||
  fail "ercs-bench-fidelity failed: $(cat "$TMP/f.log")"
grep -q '^| default | 240/20 c60 default | 1.000 | 1.000 | 2/2 | 0.0% |' "$TMP/f.md" ||
  fail "the default against itself is not rho 1 with nothing invalid: $(cat "$TMP/f.md")"
python3 - "$TMP/f.csv" <<'PY' || fail "bad CSV: $(cat "$TMP/f.csv")"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 6, rows  # 2 variants x (2 pairs + pooled)
assert {r["pair"] for r in rows} == {"snake-0:level", "starfish-0:rotation", "pooled"}
for r in rows:
    assert r["rho"] == "" or -1 <= float(r["rho"]) <= 1, r
    assert float(r["cpu_s_per_eval"]) > 0, r
    if r["variant"] == "default":
        assert r["rho"] == "1.000" and float(r["invalid_fraction"]) == 0, r
PY
echo "ok"
