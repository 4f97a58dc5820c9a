#!/usr/bin/env bash
# Results reused across sweeps (docs/usage.md): sweep B, a subset of sweep
# A's experiments with more generations and the same seed, in A's database,
# takes A's committed results for the jobs its first generations share with
# A instead of evaluating them, and its export is byte-identical to B run
# alone in a fresh database. A rerun evaluates nothing; --no-reuse evaluates
# everything (the export the same); other physics, or keys missing from an
# older build's rows until their sweep's board loads them, reuse nothing.
source "$(dirname "$0")/lib.sh"

# sweep_file NAME MORPHOLOGIES TASKS GENERATIONS
sweep_file() {
  cat >"$TMP/$1.toml" <<TOML
name = "$1"
seed = 7
experiment_seeds = "identity"
morphologies = [$2]
tasks = [$3]
replicates = 1

[ga]
population = 8
generations = $4
elitism = 2

[simulation]
locomotion_seconds = 2
rotation_seconds = 1
TOML
}
sweep_file a '"snake-1", "starfish-0"' '"level", "rotation"' 3
sweep_file b '"snake-1"' '"level", "rotation"' 5
q() { sqlite3 -readonly "$1" "$2"; }
# evaluations of sweep NAME a worker of this database ran (attempt 0: reused)
evaluated() { q "$1" "SELECT count(*) FROM evaluations v JOIN jobs j ON j.id = v.job_id JOIN sweeps s ON s.id = j.sweep_id WHERE s.name = '$2' AND v.attempt > 0"; }

# B alone: the reference export
SWEEP=$TMP/b.toml run_sweep "$TMP/fresh.db" 2 || fail "B alone failed"
export_csv "$TMP/fresh.db" >"$TMP/fresh.csv"
[ "$(stat "$TMP/fresh.db" reused_across_sweeps)" -eq 0 ] || fail "B alone reused results"

# A, then its keys removed as an older build would have left them: its
# board stores them again when it loads the sweep (a resume)
SWEEP=$TMP/a.toml run_sweep "$TMP/shared.db" 2 || fail "A failed"
q "$TMP/shared.db" "SELECT id, job_key FROM jobs ORDER BY id" >"$TMP/a-keys.txt"
[ "$(q "$TMP/shared.db" "SELECT count(*) FROM jobs WHERE job_key IS NULL OR length(job_key) <> 64")" -eq 0 ] ||
  fail "A's jobs lack keys"
sqlite3 "$TMP/shared.db" "UPDATE jobs SET job_key = NULL"
cp "$TMP/shared.db" "$TMP/unkeyed.db"
SWEEP=$TMP/b.toml run_sweep "$TMP/unkeyed.db" 1 || fail "B next to an unkeyed A failed"
[ "$(stat "$TMP/unkeyed.db" reused_across_sweeps)" -eq 0 ] || fail "B reused rows without keys"
SWEEP=$TMP/a.toml run_sweep "$TMP/shared.db" 1 || fail "resuming A failed"
grep -q "stored the job keys of" "$TMP/master.log" || fail "resuming A did not store its keys"
q "$TMP/shared.db" "SELECT id, job_key FROM jobs ORDER BY id" | cmp -s - "$TMP/a-keys.txt" ||
  fail "the keys stored on resume differ from those stored at creation"

# check (a dry run) says what A could lend
a_done=$(q "$TMP/shared.db" "SELECT count(*) FROM jobs WHERE state = 2")
"$BIN/ercs-master" check --sweep "$TMP/b.toml" --db "$TMP/shared.db" >"$TMP/check.log" 2>&1 || fail "check failed"
grep -q "sweep 'a' holds $a_done keyed results" "$TMP/check.log" || fail "check does not count A's results: $(cat "$TMP/check.log")"

# other physics: nothing reused
cp "$TMP/shared.db" "$TMP/other-physics.db"
sqlite3 "$TMP/other-physics.db" "INSERT INTO physics (fingerprint) VALUES ('other physics');
  UPDATE evaluations SET physics_id = (SELECT id FROM physics WHERE fingerprint = 'other physics')"
SWEEP=$TMP/b.toml run_sweep "$TMP/other-physics.db" 1 || fail "B next to other physics failed"
[ "$(stat "$TMP/other-physics.db" reused_across_sweeps)" -eq 0 ] || fail "B reused results of other physics"

# B in A's database: A's results for the shared jobs, the same export
SWEEP=$TMP/b.toml run_sweep "$TMP/shared.db" 2 || fail "B in A's database failed"
"$BIN/ercs-query" --db "$TMP/shared.db" --sweep b export --csv >"$TMP/shared.csv"
cmp -s "$TMP/fresh.csv" "$TMP/shared.csv" || fail "B's export after reuse differs from B alone: $(diff "$TMP/fresh.csv" "$TMP/shared.csv" | head -5)"
reused=$(stat "$TMP/shared.db" reused_across_sweeps)
# what B shares with A: its jobs of the generations A ran (0..2), whose keys are A's
shared=$(q "$TMP/shared.db" "SELECT count(*) FROM jobs b JOIN sweeps sb ON sb.id = b.sweep_id AND sb.name = 'b'
  WHERE b.generation < 3")
matched=$(q "$TMP/shared.db" "SELECT count(DISTINCT b.id) FROM jobs b JOIN sweeps sb ON sb.id = b.sweep_id AND sb.name = 'b'
  JOIN jobs a ON a.job_key = b.job_key JOIN sweeps sa ON sa.id = a.sweep_id AND sa.name = 'a'")
[ "$reused" -gt 0 ] && [ "$reused" -eq "$shared" ] && [ "$reused" -eq "$matched" ] ||
  fail "reused $reused results; B shares $shared jobs with A ($matched by key)"
total=$(q "$TMP/shared.db" "SELECT count(*) FROM jobs j JOIN sweeps s ON s.id = j.sweep_id WHERE s.name = 'b'")
[ "$(evaluated "$TMP/shared.db" b)" -eq $((total - reused)) ] ||
  fail "B's workers ran $(evaluated "$TMP/shared.db" b) jobs, expected $total - $reused"
[ "$(q "$TMP/shared.db" "SELECT count(*) FROM events ev JOIN sweeps s ON s.id = ev.sweep_id
  WHERE s.name = 'b' AND ev.kind = 'reused' AND ev.detail LIKE 'result of job % of sweep ''a'''")" -eq "$reused" ] ||
  fail "the 'reused' events do not name their sources"
grep -q "reused $reused results from sweep 'a'" "$TMP/master.log" || fail "no summary of the reuse in the log"

# a rerun: finished, nothing evaluated or reused again
before=$(q "$TMP/shared.db" "SELECT count(*) FROM evaluations")
SWEEP=$TMP/b.toml run_sweep "$TMP/shared.db" 1 || fail "rerunning B failed"
[ "$(q "$TMP/shared.db" "SELECT count(*) FROM evaluations")" -eq "$before" ] || fail "the rerun evaluated again"
[ "$(stat "$TMP/shared.db" reused_across_sweeps)" -eq "$reused" ] || fail "the rerun reused again"

# --no-reuse: B evaluates every job next to A, the export the same
SWEEP=$TMP/a.toml run_sweep "$TMP/noreuse.db" 2 || fail "A (no reuse) failed"
SWEEP=$TMP/b.toml run_sweep "$TMP/noreuse.db" 2 --no-reuse || fail "B --no-reuse failed"
[ "$(stat "$TMP/noreuse.db" reused_across_sweeps)" -eq 0 ] || fail "--no-reuse reused results"
[ "$(evaluated "$TMP/noreuse.db" b)" -eq "$total" ] || fail "--no-reuse ran $(evaluated "$TMP/noreuse.db" b) of $total jobs"
"$BIN/ercs-query" --db "$TMP/noreuse.db" --sweep b export --csv | cmp -s - "$TMP/fresh.csv" ||
  fail "B's export with --no-reuse differs from B alone"
echo "B reused $reused of its $total jobs from A; exports identical"
