#!/usr/bin/env bash
# The report of a real sweep with 3 replicates: findings at the budget of 10
# generations and at everything stored (11), bootstrap intervals per
# (morphology, task), verdicts, convergence, and each experiment's budget
# adding up to the evaluations the ledger holds.
source "$(dirname "$0")/lib.sh"
cat >"$TMP/rep.toml" <<'TOML'
name = "replicates"
seed = 5
experiment_seeds = "identity"
morphologies = ["snake-1", "snake-2", "starfish-0", "starfish-1", "insect-0", "insect-1"]
tasks = ["level", "rotation"]
replicates = 3

[ga]
population = 4
generations = 11
elitism = 1

[simulation]
locomotion_seconds = 1
rotation_seconds = 1
TOML
SWEEP=$TMP/rep.toml run_sweep "$TMP/rep.db" 2 || fail "sweep failed"
"$BIN/ercs-query" --db "$TMP/rep.db" report --no-gaits --gnuplot "" --out "$TMP/report" >"$TMP/report.log" 2>&1 ||
  fail "report failed: $(tail -3 "$TMP/report.log")"
R=$TMP/report
# two budgets: 10 and everything stored (11)
for g in 10 11; do
  grep -q "^$g,best type at level,starfish," "$R/verdicts.csv" || fail "no verdict on the best type at $g generations"
  grep -q "^$g,best instance at rotation,starfish-3," "$R/verdicts.csv" || fail "no best-instance verdict at $g"
  grep -q "^$g,H1: " "$R/verdicts.csv" || fail "no H1 verdict at $g"
done
grep -q "^10 generations: " <(sed 's/<[^>]*>/\n/g' "$R/index.html") || fail "the page does not show the 10-generation findings"
grep -q "statements this report cannot make" "$R/index.html" && fail "3 replicates, yet the page says it cannot state things"
# 3 replicates: every (morphology, task) has a bootstrap interval around its mean
awk -F, 'NR > 1 && $1 == 11 { if ($6 != 3 || $8 == "" || $9 == "" || $8 > $7 || $9 < $7) bad = 1; n++ }
         END { exit !(n == 12 && !bad) }' "$R/replicate_stats.csv" || fail "replicate_stats.csv lacks intervals"
# type tests use instances (each instance's replicate mean), not pooled replicates
awk -F, 'NR > 1 && ($3 != "instances" || $5 != 6) { exit 1 }' "$R/type_tests.csv" || fail "type tests pool replicates"
# the budgets add up to what the ledger evaluated
total=$(awk -F, 'NR > 1 { s += $9 } END { print s }' "$R/budgets.csv")
[ "$total" -eq "$(stat "$TMP/rep.db" evaluations)" ] || fail "budgets.csv counts $total evaluations"
awk -F, 'NR > 1 && ($7 != 11 || $8 != 44) { exit 1 }' "$R/budgets.csv" || fail "each experiment bred 11 x 4 chromosomes"
# convergence: 3 types x 2 tasks x 11 generations
[ "$(($(wc -l <"$R/convergence.csv") - 1))" -eq 66 ] || fail "convergence.csv has $(wc -l <"$R/convergence.csv") lines"
# one optimizer: no comparison, one line saying what it needs
ls "$R"/optimizer_*.csv >/dev/null 2>&1 && fail "optimizer tables for a sweep of one optimizer"
grep -q "This sweep runs one optimizer (ga): comparing optimizers needs an optimizers" "$R/index.html" ||
  fail "the page does not say the comparison needs an optimizers axis"
echo "ok: report with replicates ($(wc -l <"$R/verdicts.csv") verdict lines)"
