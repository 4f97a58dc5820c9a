#!/usr/bin/env bash
# The report of a real sweep comparing optimizers (issue 17): without
# --optimizer the study sections cover ga (listed second), with it the one
# named; the Optimizers compared section covers both either way, its curves
# never decrease, its evaluation counts are the ledger's distinct jobs per
# experiment, and tests/bench/optimizer_curves.py computes the same numbers.
source "$(dirname "$0")/lib.sh"
need_tool python3
cat >"$TMP/opt.toml" <<'TOML'
name = "optreport"
seed = 17
morphologies = ["snake-1", "starfish-0"]
tasks = ["level"]
optimizers = ["cmaes", "ga"]
replicates = 3

[ga]
population = 8
generations = 5      # the budget: 40 individuals per experiment
elitism = 2

[simulation]
locomotion_seconds = 1
rotation_seconds = 1
TOML
DB=$TMP/opt.db
SWEEP=$TMP/opt.toml run_sweep "$DB" 2 || fail "sweep failed"
# report DIR [args...]
report() {
  local out=$1; shift
  "$BIN/ercs-query" --db "$DB" report --no-gaits --out "$out" "$@" >"$TMP/report.log" 2>&1 ||
    fail "report $* failed: $(tail -3 "$TMP/report.log")"
}
report "$TMP/r"
R=$TMP/r
for f in optimizer_curves.csv optimizer_summary.csv; do [ -s "$R/$f" ] || fail "no $f"; done
grep -q '<h2 id="optimizers">Optimizers compared</h2>' "$R/index.html" || fail "no Optimizers compared section"
grep -q 'cover the experiments of <b>ga</b> only (the default' "$R/index.html" || fail "the page does not say ga is covered"
grep -q '<b>cmaes</b>: at most half of the GA' "$R/index.html" || fail "no hypothesis count for cmaes"
if command -v gnuplot >/dev/null; then
  [ -s "$R/plots/optimizers_0_level.svg" ] || fail "no optimizers figure: $(tail -3 "$R/plots/gnuplot.log")"
fi
# the study sections: ga's experiments only
ledger_ids() { sqlite3 -readonly "$DB" "SELECT idx FROM experiments WHERE optimizer = '$1' ORDER BY idx" | tr '\n' ' '; }
report_ids() { awk -F, 'NR > 1 { printf "%s ", $1 }' "$1/experiments.csv"; }
[ "$(report_ids "$R")" = "$(ledger_ids ga)" ] || fail "experiments.csv has $(report_ids "$R"), not ga's $(ledger_ids ga)"

# summary: 2 morphologies x 2 optimizers, 3 replicates, a budget of 40 each
C=$R/optimizer_summary.csv
head -1 "$C" | grep -qx 'morphology,type,task,task_name,optimizer,replicates,budget,evaluations,final_best,final_best_ci95_low,final_best_ci95_high,ga_final_best,reached,evaluations_to_reach,ga_evaluations_to_reach,ratio_to_ga,art,ga_art,art_ratio_to_ga' ||
  fail "optimizer_summary.csv header: $(head -1 "$C")"
[ "$(($(wc -l <"$C") - 1))" -eq 4 ] || fail "optimizer_summary.csv has $(wc -l <"$C") lines"
awk -F, 'NR > 1 && ($6 != 3 || $7 != 40 || $12 == "") { exit 1 }' "$C" || fail "replicates, budget or target wrong"
# the GA against itself: ratio 1 once a replicate reaches its mean (one always does)
awk -F, 'NR > 1 && $5 == "ga" && ($13 < 1 || $14 != $15 || $16 != 1) { exit 1 }' "$C" || fail "ga's own ratio is not 1"

# evaluations: per (morphology, optimizer) the mean over replicates of the
# distinct jobs with a result in v_individuals (all of them: the sweep is done)
sqlite3 -readonly -csv "$DB" "SELECT morphology, optimizer, printf('%.12g', AVG(n)) FROM (
  SELECT morphology, optimizer, experiment, COUNT(DISTINCT job_id) AS n FROM v_individuals
  WHERE fitness IS NOT NULL GROUP BY experiment) GROUP BY morphology, optimizer ORDER BY 1, 2" >"$TMP/ledger.csv"
awk -F, 'NR > 1 { print $1 "," $5 "," $8 }' "$C" | sort >"$TMP/report_evals.csv"
cmp <(sort "$TMP/ledger.csv") "$TMP/report_evals.csv" ||
  fail "evaluations differ from the ledger: $(diff <(sort "$TMP/ledger.csv") "$TMP/report_evals.csv")"
[ "$(sqlite3 -readonly "$DB" "SELECT COUNT(*) FROM v_individuals WHERE fitness IS NULL")" -eq 0 ] || fail "pending individuals"
total=$(awk -F, 'NR > 1 { s += $6 * $8 } END { print s }' "$C")
[ "$total" -eq "$(stat "$DB" evaluations)" ] || fail "the summary counts $total evaluations"

# curves: evaluations 1, 2, ... per (morphology, task, optimizer), the mean
# never decreasing, the longest replicate's count last
awk -F, 'NR > 1 { k = $1 "," $3 "," $5
                  if (k == prev && ($6 != n + 1 || $8 < m)) bad = 1
                  if (k != prev && $6 != 1) bad = 1
                  prev = k; n = $6; m = $8; last[k] = $6 }
         END { for (k in last) print k "," last[k]; exit bad }' "$R/optimizer_curves.csv" | sort >"$TMP/longest.csv" ||
  fail "a curve decreases or skips an evaluation count"
sqlite3 -readonly -csv "$DB" "SELECT morphology, task, optimizer, MAX(n) FROM (
  SELECT morphology, task, optimizer, COUNT(DISTINCT job_id) AS n FROM v_individuals
  WHERE fitness IS NOT NULL GROUP BY experiment) GROUP BY 1, 2, 3" | sort >"$TMP/ledger_longest.csv"
cmp "$TMP/ledger_longest.csv" "$TMP/longest.csv" || fail "curve lengths differ from the ledger"

# --optimizer cmaes: the study sections change, the comparison does not
report "$TMP/c" --gnuplot "" --optimizer cmaes
[ "$(report_ids "$TMP/c")" = "$(ledger_ids cmaes)" ] || fail "--optimizer cmaes covers $(report_ids "$TMP/c")"
grep -q 'cover the experiments of <b>cmaes</b> only (chosen with' "$TMP/c/index.html" || fail "the page does not say cmaes was chosen"
for f in optimizer_curves.csv optimizer_summary.csv; do cmp "$R/$f" "$TMP/c/$f" || fail "$f depends on --optimizer"; done

# the python script: the same numbers (its t quantiles from a 3-decimal table)
python3 "$SRC/tests/bench/optimizer_curves.py" "$DB" --out "$TMP/py" --no-plot >"$TMP/py.log" 2>&1 ||
  fail "optimizer_curves.py failed: $(tail -3 "$TMP/py.log")"
python3 - "$R" "$TMP/py" <<'PY' || fail "optimizer_curves.py disagrees with the report"
import csv, math, sys
rep, py = sys.argv[1], sys.argv[2]
def rows(path): return list(csv.DictReader(open(path)))
def close(a, b, rel):
    return (a == "" and b == "") or (a != "" and b != "" and math.isclose(float(a), float(b), rel_tol=rel, abs_tol=1e-12))
bad = []
pc = {(r["morphology"], r["task"], r["optimizer"], r["evaluations"]): r for r in rows(py + "/curves.csv")}
curves = rows(rep + "/optimizer_curves.csv")
for r in curves:
    p = pc.pop((r["morphology"], r["task_name"], r["optimizer"], r["evaluations"]), None)
    if p is None or p["replicates"] != r["replicates"] or not close(p["mean_best"], r["mean_best"], 1e-8):
        bad.append(("curve", r, p))
    elif not close(p["ci95"], "0" if r["ci95_low"] == "" else f'{(float(r["ci95_high"]) - float(r["ci95_low"])) / 2}', 1e-3):
        bad.append(("ci95", r, p))
bad += [("curve only in python", k) for k in pc]
ps = {(r["morphology"], r["task"], r["optimizer"]): r for r in rows(py + "/summary.csv")}
for r in rows(rep + "/optimizer_summary.csv"):
    p = ps.pop((r["morphology"], r["task_name"], r["optimizer"]), None)
    pairs = [("replicates", "replicates"), ("evaluations", "evaluations"), ("final_best", "final_best"),
             ("reached", "reached"), ("evaluations_to_reach", "evaluations_to_reach"), ("ratio_to_ga", "ratio_to_ga"),
             ("art", "art"), ("art_ratio_to_ga", "art_ratio_to_ga")]
    if p is None or not all(close(p[a], r[b], 1e-8) for a, b in pairs):
        bad.append(("summary", r, p))
bad += [("summary only in python", k) for k in ps]
for b in bad[:5]: print(b)
print(f"{len(curves)} curve points compared, {len(bad)} disagree")
sys.exit(1 if bad else 0)
PY
echo "ok: optimizers compared ($(($(wc -l <"$R/optimizer_curves.csv") - 1)) curve points, python agrees)"
