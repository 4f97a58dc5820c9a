#!/usr/bin/env bash
# Master crash: kill -9 of the master at several moments of one sweep, three
# of them while it is inside a write or sync of the ledger's WAL (a commit in
# progress, caught with kill_in_commit.py; with one worker nearly every
# commit carries a result) and two at random moments; every restart resumes,
# and the last run finishes with the fault-free export.
#
# "No result whose commit returned is evaluated again":
#  - as many accepted evaluations as the fault-free run and 0 duplicates (the
#    local workers die with their master, so no late result can come back;
#    a re-run committed job would show as a duplicate);
#  - every stored evaluation comes from its job's last lease
#    (evaluations.attempt = jobs.attempts): no job was leased again after its
#    result was committed. A result received but not yet committed when the
#    master died is lost with it and its job leased again; that is allowed.
source "$(dirname "$0")/lib.sh"
need_root "reading /proc/PID/syscall of the master"
use_reference
total=$(stat "$REF_DB" evaluations)
db=$TMP/crash.db
plan=(commit random commit random commit)
in_commit=0
for kind in "${plan[@]}"; do
  before=$( [ -f "$db" ] && stat "$db" evaluations || echo 0)
  # one worker, so that five runs fit in the sweep; each commits a result
  # before it is killed
  start_sweep "$db" 1
  if [ "$kind" = commit ]; then
    what=$(python3 "$FAULTS_DIR/kill_in_commit.py" "$MASTER" "$db" 60 $((before + 1))) ||
      fail "no commit of the master caught within 60 s (kill_in_commit.py exit $?)"
    in_commit=$((in_commit + 1))
  else
    wait_until 60 "progress after restart" evaluations_at_least "$db" $((before + 1))
    # at most 0.29 s: evaluations take about 30 ms here, so a longer wait can
    # use up the sweep before the last kill (seen: 96 of 104 after 4 kills)
    sleep "0.$((RANDOM % 3))$((RANDOM % 10))"
    kill -9 "$MASTER" 2>/dev/null || fail "the master ended before its random kill: the sweep is too short"
    what="a random moment"
  fi
  RC=0
  wait "$MASTER" 2>/dev/null || RC=$?
  [ "$RC" -eq 137 ] || fail "the master exited with $RC before its kill (the sweep is too short?)"
  integrity_ok "$db"
  echo "$SECONDS s: killed the master during $what after $(stat "$db" evaluations) of $total results"
done
run_sweep "$db" 2 || fail "the last resumed run failed"
resumes=$(grep -c "experiments, resuming" "$TMP/master.log" || true)
[ "$resumes" -eq "${#plan[@]}" ] || fail "$resumes runs resumed, expected ${#plan[@]}"
finish_against_reference "$db"
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "$(stat "$db" evaluations) evaluations, expected $total"
[ "$(stat "$db" duplicates)" -eq 0 ] || fail "a committed job was evaluated again (duplicates)"
relased=$(sql "$db" "SELECT count(*) FROM jobs j JOIN evaluations v ON v.job_id = j.id WHERE v.attempt != j.attempts")
[ "$relased" -eq 0 ] || fail "$relased jobs were leased again after their result was committed"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "a job was quarantined"
echo "ok: ${#plan[@]} master kills ($in_commit mid-commit), every restart resumed, same export, no result evaluated twice"
