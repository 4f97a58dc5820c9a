#!/usr/bin/env bash
# A finished sweep grows (more generations and replicates, then appended
# morphologies and tasks) and continues: nothing committed is evaluated again,
# and the export is byte-identical to a fresh run of the larger file. Any
# other change is refused, naming the difference, with nothing written.
source "$(dirname "$0")/lib.sh"

# sweep_file NAME MORPHOLOGIES TASKS REPLICATES GENERATIONS [POPULATION]
sweep_file() {
  cat >"$TMP/$1.toml" <<TOML
name = "grow"
seed = 11
experiment_seeds = "identity"
morphologies = [$2]
tasks = [$3]
replicates = $4

[ga]
population = ${6:-6}
generations = $5
elitism = 2

[simulation]
locomotion_seconds = 2
rotation_seconds = 1
TOML
}
# small -> mid moves (snake-1, rotation, 0) from experiment 1 to 2: the
# stored experiments are renumbered; mid -> large appends a task and a morphology
sweep_file small '"snake-1"' '"level", "rotation"' 1 2
sweep_file mid '"snake-1"' '"level", "rotation"' 2 3
sweep_file large '"snake-1", "starfish-0"' '"level", "rotation", "slippery"' 2 3
sweep_file other '"snake-1"' '"level", "rotation"' 2 3 8   # population 8: not growth

SWEEP=$TMP/small.toml run_sweep "$TMP/grown.db" 2 || fail "small run failed"
sqlite3 "$TMP/grown.db" "SELECT job_id, wall_s, worker FROM evaluations ORDER BY job_id" >"$TMP/small-evals.txt"
[ -s "$TMP/small-evals.txt" ] || fail "the small run evaluated nothing"

# A change that is not growth is refused, names the field, and writes nothing.
sum=$(sha256sum <"$TMP/grown.db")
set +e
SWEEP=$TMP/other.toml run_sweep "$TMP/grown.db" 1 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "population change: exit $rc, expected 2"
grep -q "with other settings: field 'ga.population' is 8 in the file, 6 in the stored sweep" "$TMP/master.log" || fail "the refusal does not name ga: $(tail -3 "$TMP/master.log")"
[ "$(sha256sum <"$TMP/grown.db")" = "$sum" ] || fail "the refused run changed the database"

# `check` says what `run` would do, writing nothing.
"$BIN/ercs-master" check --sweep "$TMP/mid.toml" --db "$TMP/grown.db" >"$TMP/check.log" 2>&1 || fail "check refused growth"
grep -q "which this file grows (ga.generations 2 -> 3, replicates 1 -> 2: 2 experiments added); \`run\` would extend it" \
  "$TMP/check.log" || fail "check does not say it would extend: $(cat "$TMP/check.log")"
set +e
"$BIN/ercs-master" check --sweep "$TMP/other.toml" --db "$TMP/grown.db" >"$TMP/check.log" 2>&1; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "field 'ga.population' is 8" "$TMP/check.log" || fail "check: $rc $(cat "$TMP/check.log")"
[ "$(sha256sum <"$TMP/grown.db")" = "$sum" ] || fail "check changed the database"

# Grow twice: generations and replicates; then morphologies and tasks.
SWEEP=$TMP/mid.toml run_sweep "$TMP/grown.db" 2 || fail "extending to mid failed"
grep -q "extending sweep 'grow': ga.generations 2 -> 3, replicates 1 -> 2" "$TMP/master.log" ||
  fail "no extension logged: $(tail -3 "$TMP/master.log")"
[ "$(sqlite3 "$TMP/grown.db" "SELECT task, replicate FROM experiments WHERE idx = 2")" = "1|0" ] ||
  fail "(snake-1, rotation, 0) was not moved to experiment 2"
SWEEP=$TMP/large.toml run_sweep "$TMP/grown.db" 2 || fail "extending to large failed"
grep -q "morphologies 1 -> 2, tasks 2 -> 3; 4 experiments stored, 8 added" "$TMP/master.log" ||
  fail "second extension not logged: $(tail -3 "$TMP/master.log")"

# nothing committed was evaluated again: the small run's evaluations are
# there untouched (a re-evaluation would have another wall time or worker),
# and no result came twice
sqlite3 "$TMP/grown.db" "SELECT job_id, wall_s, worker FROM evaluations ORDER BY job_id" |
  head -n "$(wc -l <"$TMP/small-evals.txt")" >"$TMP/kept-evals.txt"
cmp "$TMP/small-evals.txt" "$TMP/kept-evals.txt" || fail "the small run's evaluations changed"
[ "$(stat "$TMP/grown.db" duplicates)" -eq 0 ] || fail "results came twice"

SWEEP=$TMP/large.toml run_sweep "$TMP/fresh.db" 2 || fail "fresh large run failed"
export_csv "$TMP/grown.db" >"$TMP/grown.csv"
export_csv "$TMP/fresh.db" >"$TMP/fresh.csv"
cmp "$TMP/grown.csv" "$TMP/fresh.csv" || fail "the grown sweep's export differs from a fresh run of the larger file"
[ "$(stat "$TMP/grown.db" evaluations)" -eq "$(stat "$TMP/fresh.db" evaluations)" ] ||
  fail "the grown sweep ran another number of evaluations than the fresh one"
[ "$(cut -d, -f1 "$TMP/fresh.csv" | sort -u | wc -l)" -eq 13 ] || fail "expected 12 experiments in the export"

# a replay recomputes an identity-seeded job's seed from the ledger: experiment
# 1 was (snake-1, level, replicate 1), added by the first extension
"$BIN/ercs-worker" replay --db "$TMP/grown.db" --experiment 1 --out "$TMP/gait" >"$TMP/replay.log" 2>&1 ||
  fail "replay failed: $(tail -3 "$TMP/replay.log")"
grep -q "fitness reproduced bit for bit" "$TMP/replay.log" || fail "replay did not reproduce: $(tail -3 "$TMP/replay.log")"

# Seeded by identity, another sweep (other name, a subset of the pairs, more
# generations) draws the same streams: its first 3 generations of
# (starfish-0, rotation) are the large sweep's, bit for bit (what
# deploy/sweeps/study-pilot-30.toml relies on).
sed -e 's/name = "grow"/name = "subset"/' -e 's/morphologies = .*/morphologies = ["starfish-0"]/' \
  -e 's/tasks = .*/tasks = ["rotation"]/' -e 's/generations = 3/generations = 4/' "$TMP/large.toml" >"$TMP/subset.toml"
SWEEP=$TMP/subset.toml run_sweep "$TMP/subset.db" 2 || fail "subset run failed"
export_csv "$TMP/subset.db" | awk -F, 'NR > 1 && $6 < 3' | cut -d, -f2- >"$TMP/subset-rows.csv"
awk -F, '$2 == "starfish-0" && $4 == "rotation" && $6 < 3' "$TMP/fresh.csv" | cut -d, -f2- >"$TMP/large-rows.csv"
[ -s "$TMP/large-rows.csv" ] || fail "no (starfish-0, rotation) rows in the large export"
cmp "$TMP/subset-rows.csv" "$TMP/large-rows.csv" || fail "identity-seeded experiments differ between sweeps"

# A sweep seeded by position cannot grow its replicates where that moves its
# experiments (two tasks: (snake-1, rotation, 0) would go from 1 to 2):
# refused, nothing written.
sed -e '/experiment_seeds/d' -e 's/tasks = .*/tasks = ["level", "rotation"]/' "$TMP/small.toml" >"$TMP/byindex.toml"
sed -e 's/replicates = 1/replicates = 2/' "$TMP/byindex.toml" >"$TMP/byindex2.toml"
SWEEP=$TMP/byindex.toml run_sweep "$TMP/index.db" 1 || fail "index-seeded run failed"
sum=$(sha256sum <"$TMP/index.db")
set +e
SWEEP=$TMP/byindex2.toml run_sweep "$TMP/index.db" 1; rc=$?
set -e
[ $rc -eq 2 ] || fail "index-seeded replicates growth: exit $rc, expected 2"
grep -q 'seeded by position (experiment_seeds = "index"' "$TMP/master.log" || fail "no clear message"
[ "$(sha256sum <"$TMP/index.db")" = "$sum" ] || fail "the refused run changed the database"
echo "ok: grown export identical to a fresh run ($(wc -l <"$TMP/fresh.csv") lines)"
