#!/usr/bin/env bash
# The report's Robustness section (issue 15) on a real sweep with a held-out
# panel: transfer-matrix heat maps, robustness.csv equal to `ercs-query
# robustness --json`, each champion's worst scenario rendered (and
# reproduced) or its replay command printed (and working); with --tasks own
# the page says only the diagonal exists; without a panel one line and no
# robustness files.
SWEEP=${ERCS_SOURCE_DIR:?}/tests/e2e/robust.toml
source "$(dirname "$0")/lib.sh"
need_tool python3

run_sweep "$TMP/sweep.db" 2 || fail "sweep failed"
cp "$TMP/sweep.db" "$TMP/own.db"
report() {  # DB OUT [args...]
  local db=$1 out=$2; shift 2
  "$BIN/ercs-query" --db "$db" report --out "$out" --jobs 2 "$@" >>"$TMP/report.log" 2>&1 ||
    fail "report of $db failed: $(tail -3 "$TMP/report.log")"
}
text() { sed 's/<[^>]*>//g' "$1/index.html" >"$1/page.txt"; cat "$1/page.txt"; }  # no grep -q on a pipe: SIGPIPE

# no panel: one line, no robustness files or plots
report "$TMP/sweep.db" "$TMP/none" --no-gaits
[ "$(text "$TMP/none" | grep -A1 '^Robustness' | grep -c 'No held-out panel yet')" -eq 1 ] ||
  fail "no one-line statement without a panel"
ls "$TMP/none" "$TMP/none/plots" | grep -E 'robustness|transfer' && fail "robustness files without a panel"

panel() {  # DB TASKS
  "$BIN/ercs-master" panel --db "$1" --scenarios 10 --tasks "$2" --local-workers 2 \
    --bind "tcp://127.0.0.1:$(free_port)" >>"$TMP/panel.log" 2>&1 || fail "panel --tasks $2 failed"
}
panel "$TMP/sweep.db" all
"$BIN/ercs-query" --db "$TMP/sweep.db" --json robustness >"$TMP/robustness.json"
report "$TMP/sweep.db" "$TMP/all"
R=$TMP/all
grep -q '<h2 id="robustness">' "$R/index.html" || fail "no Robustness section"
for ty in 0_snake 1_starfish; do
  [ -s "$R/plots/transfer_$ty.svg" ] || fail "no heat map transfer_$ty.svg"
  grep -q "plots/transfer_$ty.svg" "$R/index.html" || fail "the page does not show transfer_$ty.svg"
done
grep -q 'plots/robustness_scatter.svg' "$R/index.html" || fail "no nominal / held-out scatter plot"
for f in robustness.csv transfer_matrix.csv robustness_types.csv; do
  grep -q "<a href=\"$f\">$f</a>" "$R/index.html" || fail "$f is not in the page's file list"
done
# 2 morphologies x 2 trained tasks x 2 scored tasks
[ "$(($(wc -l <"$R/transfer_matrix.csv") - 1))" -eq 8 ] || fail "transfer_matrix.csv: $(cat "$R/transfer_matrix.csv")"
# robustness.csv is ercs-query robustness (CSV numbers: 12 significant digits),
# and every own-task row links a reproduced replay of its worst scenario
python3 - "$R" "$TMP/robustness.json" <<'PY' || fail "robustness.csv differs from ercs-query robustness"
import csv, json, os, sys
out, ref = sys.argv[1], json.load(open(sys.argv[2]))
rows = list(csv.DictReader(open(os.path.join(out, "robustness.csv"))))
assert len(rows) == len(ref["rows"]) == 8, (len(rows), len(ref["rows"]))
own = 0
for r, j in zip(rows, ref["rows"]):
    for k in ("experiment", "morphology", "trained_task", "task", "scenarios", "worst_scenario"):
        assert r[k] == str(j[k]), (k, r[k], j[k])
    for k in ("nominal", "mean", "iqm", "worst", "cvar10", "ci_low", "ci_high"):
        assert float(r[k]) == float("%.12g" % j[k]), (k, r[k], j[k])
    assert r["replay"].endswith("--panel %d --task %s --scenario %d --out worst-%s-%s"
                                % (ref["panel"], j["task"], j["worst_scenario"], j["experiment"], j["task"])), r["replay"]
    if j["task"] == j["trained_task"]:
        own += 1
        assert r["replay_check"] == "reproduced", r
        assert os.path.isfile(os.path.join(out, r["gait"])) and os.path.isfile(os.path.join(out, r["gltf"])), r
    else:
        assert r["gait"] == "", r
assert own == 4, own
PY
grep -q "watch worst" "$R/index.html" || fail "the page does not link the worst scenarios' gaits"

# without gaits the page prints the command, and it replays bit for bit
report "$TMP/sweep.db" "$TMP/nogaits" --no-gaits
cmd=$(awk -F, 'NR == 2 { print $15 }' "$TMP/nogaits/robustness.csv")
grep -qF "$cmd" "$TMP/nogaits/index.html" || fail "the page does not print the replay command: $cmd"
# shellcheck disable=SC2086  # the command's words
(cd "$TMP" && "$BIN/ercs-worker" ${cmd#ercs-worker } >"$TMP/replay.log" 2>&1) || fail "printed command failed: $cmd"
grep -q "fitness reproduced bit for bit" "$TMP/replay.log" || fail "printed command did not reproduce: $cmd"
set +e
"$BIN/ercs-worker" replay --db "$TMP/sweep.db" --experiment 0 --panel 9 --task level --out "$TMP/x" 2>"$TMP/err.log"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "panel 9 not found in sweep 'robust' (it has 1)" "$TMP/err.log" ||
  fail "unknown panel: exit $rc, $(cat "$TMP/err.log")"

# --tasks own: only the diagonal, and the page says what the rest needs
panel "$TMP/own.db" own
report "$TMP/own.db" "$TMP/own" --no-gaits
text "$TMP/own" >/dev/null
grep -q "only the diagonal of the transfer matrix exists" "$TMP/own/page.txt" || fail "--tasks own: no note on the diagonal"
grep -q -- "--tasks all" "$TMP/own/index.html" || fail "--tasks own: the page does not name --tasks all"
[ "$(($(wc -l <"$TMP/own/transfer_matrix.csv") - 1))" -eq 4 ] || fail "--tasks own: transfer_matrix.csv has off-diagonal rows"
[ -s "$TMP/own/plots/transfer_0_snake.svg" ] || fail "--tasks own: no heat map"
echo "ok: robustness section with $(($(wc -l <"$R/robustness.csv") - 1)) rows, 4 worst scenarios reproduced"
