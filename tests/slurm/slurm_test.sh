#!/usr/bin/env bash
# Slurm end to end: a private single-node Slurm cluster (munged, slurmctld and
# slurmd under a temporary folder, on free ports) runs deploy/slurm's scripts:
#  1. ercs-sweep.sbatch on tests/e2e/tiny.toml: the job COMPLETES, the
#     database is finished and exports exactly what a plain local run does;
#     the shared-storage copy (ERCS_DB_COPY) holds the same results;
#  2. the same script resubmitted after the local database is lost: it is
#     restored from the copy and the job completes without evaluating again;
#  3. CURVE, with keys made by `ercs-master keygen` in a 0700 folder
#     (ERCS_CURVE_DIR): the master binds every interface and the workers
#     connect by host name, then the master binds the node's non-loopback
#     address with a workers/ allow-list folder; both complete with the same
#     export, the allowed key joins and no secret key is logged; a missing
#     and a group-readable key file are refused (FAILED, exit code 2);
#  4. a slower sweep that is requeued with `scontrol requeue` mid-sweep, gets
#     extra workers from ercs-add-workers.sbatch, then is stopped as at its
#     time limit (USR1 to the batch shell) and requeues itself: it completes
#     with no duplicate, as many evaluations as an undisturbed run and the
#     same export;
#  5. ercs-add-workers.sbatch for a sweep job that has ended stops by itself.
# Needs root (slurmd): skipped without it. Slurm and munge come from
# deploy/install-deps.sh; the test fails, saying so, when they are missing.
# ERCS_SLURM_TEST_KEEP=1 keeps the temporary folder (logs, job output) on success.
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
SBATCH_SWEEP=$SRC/deploy/slurm/ercs-sweep.sbatch
SBATCH_ADD=$SRC/deploy/slurm/ercs-add-workers.sbatch
T0=$(date +%s)

say() { echo "[slurm_test +$(($(date +%s) - T0))s] $*"; }

# Debian's python3 (a pyenv shim in PATH can take a second per start)
PY=$(command -v /usr/bin/python3 || command -v python3) || fail "python3 is needed"

need_root "slurmd runs jobs as their user"

# --- packages ------------------------------------------------------------------

for c in slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client munged:munge sqlite3:sqlite3; do
  need_tool "${c%%:*}" "${c#*:}"
done

# --- the private cluster ---------------------------------------------------------

TMP=$(mktemp -d /tmp/ercs-slurm.XXXXXX)
chmod 700 "$TMP"
M=$TMP/munge
S=$TMP/slurm
mkdir -p "$M"/{etc,run,lib,log} "$S"/{state,spool,run,log} "$TMP"/{node,shared,out}
chmod 700 "$M" "$M"/*
export SLURM_CONF=$S/slurm.conf

# A private copy of the binaries: every run of a requeued job must use the
# same ones, even if the build is replaced meanwhile.
mkdir "$TMP/bin"
for b in ercs-master ercs-worker ercs-query; do
  [ -x "$BIN/$b" ] || fail "no executable $BIN/$b"
  cp "$BIN/$b" "$TMP/bin/" || fail "cannot copy $BIN/$b"
done
BIN=$TMP/bin

# Pid files of the daemons we start, stopped in this order.
PIDFILES=("$S/run/slurmd.pid" "$S/run/slurmctld.pid" "$M/run/munged.pid")
MASTER_PIDS=()

show_logs() {
  for f in "$S"/log/slurmctld.log "$S"/log/slurmd.log "$M"/log/munged.log; do
    [ -f "$f" ] && { echo "==== $f (last 60 lines)"; tail -60 "$f"; }
  done
  echo "==== scontrol show jobs"
  scontrol show jobs 2>/dev/null || true
  for f in "$TMP"/out/*; do
    [ -f "$f" ] && { echo "==== $f (last 40 lines)"; tail -40 "$f"; }
  done
  return 0
}

stop_daemons() {
  # jobs first: their slurmstepd processes would outlive slurmd
  if [ -f "$S/run/slurmctld.pid" ] && kill -0 "$(cat "$S/run/slurmctld.pid")" 2>/dev/null; then
    scancel --full --quiet --partition ercs 2>/dev/null || true
    for _ in $(seq 1 40); do
      [ -z "$(squeue -h -t RUNNING,COMPLETING,CONFIGURING 2>/dev/null)" ] && break
      sleep 0.5
    done
    # whatever a job left behind, by the pids slurmd reports for it
    local left
    left=$(scontrol listpids 2>/dev/null | awk 'NR > 1 && $1 ~ /^[0-9]+$/ {print $1}') || true
    for p in $left; do kill -KILL "$p" 2>/dev/null || true; done
  fi
  # `timeout` passes SIGTERM on to the reference master it runs
  for p in "${MASTER_PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for f in "${PIDFILES[@]}"; do
    [ -f "$f" ] || continue
    local pid
    pid=$(cat "$f" 2>/dev/null) || continue
    [[ $pid =~ ^[0-9]+$ ]] || continue
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "warning: $(basename "$f" .pid) ($pid) ignored SIGTERM; killing it" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
}

cleanup() {
  local rc=$?
  trap - EXIT
  # best effort from here on: nothing may stop us before the daemons are stopped
  set +e
  if [ $rc -ne 0 ]; then
    echo "--- slurm test failed (rc=$rc) after $(($(date +%s) - T0)) s; files in $TMP"
    show_logs
  fi
  stop_daemons
  if [ $rc -eq 0 ] && [ -z "${ERCS_SLURM_TEST_KEEP:-}" ]; then rm -rf "$TMP"; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# wait_until SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s.
wait_until() {
  local limit=$1 what=$2
  shift 2
  local end=$(($(date +%s) + limit))
  until "$@"; do
    [ "$(date +%s)" -lt "$end" ] || fail "timed out after ${limit}s waiting for $what"
    sleep 0.2
  done
}

# Three free TCP ports (slurmctld, slurmd, a master).
CTLD_PORT=$(free_port) SLURMD_PORT=$(free_port) MASTER_PORT=$(free_port)
HOST=$(hostname -s)
CPUS=$(nproc)

say "munged on $M/run/munge.socket"
mungekey --create --keyfile="$M/etc/munge.key" >/dev/null 2>&1 ||
  { dd if=/dev/urandom of="$M/etc/munge.key" bs=1024 count=1 status=none && chmod 600 "$M/etc/munge.key"; }
munged --socket="$M/run/munge.socket" --key-file="$M/etc/munge.key" --pid-file="$M/run/munged.pid" \
  --log-file="$M/log/munged.log" --seed-file="$M/lib/munged.seed" --force ||
  fail "munged did not start"
wait_until 20 "munged's pid file" test -s "$M/run/munged.pid"
wait_until 20 "munge to encode and decode a credential" \
  bash -c "munge -n -S '$M/run/munge.socket' | unmunge -S '$M/run/munge.socket' >/dev/null 2>&1"

# cred_expire: a requeued job waits cred_expire + 1 s before it may start again
# (default 120 s); sched_interval: how often pending jobs are looked at.
cat >"$SLURM_CONF" <<EOF
ClusterName=ercstest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$M/run/munge.socket,cred_expire=10
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/run/slurmctld.pid
SlurmdPidFile=$S/run/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
ReturnToService=2
KillWait=10
MinJobAge=600
MailProg=/bin/true
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=ercs Nodes=$HOST Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
EOF

say "slurmctld on port $CTLD_PORT, slurmd on port $SLURMD_PORT ($HOST, $CPUS CPUs)"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
wait_until 30 "slurmctld to answer" bash -c 'scontrol ping 2>/dev/null | grep -q UP'
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
node_idle() { [ "$(sinfo -h -n "$HOST" -o %T 2>/dev/null)" = idle ]; }
wait_until 60 "sinfo to show $HOST idle (now: $(sinfo -h -n "$HOST" -o %T 2>/dev/null))" node_idle
say "cluster up"

# --- helpers -----------------------------------------------------------------------

# job_field JOB FIELD: one field of `scontrol show job` (JobState, ExitCode, Restarts, ...)
job_field() { scontrol show job "$1" -o 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n1; }
job_state() { job_field "$1" JobState; }
job_ended() { case $(job_state "$1") in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | PREEMPTED | BOOT_FAIL | DEADLINE) return 0 ;; esac; return 1; }
job_running() { [ "$(job_state "$1")" = RUNNING ]; }
# expect_completed JOB: the job ended COMPLETED with exit code 0:0.
expect_completed() {
  local state code
  state=$(job_state "$1")
  code=$(job_field "$1" ExitCode)
  [ "$state" = COMPLETED ] && [ "$code" = 0:0 ] ||
    fail "job $1 ended $state with exit code $code (want COMPLETED 0:0); output in $TMP/out"
}
evaluations() { sqlite3 -readonly "$1" "SELECT count(*) FROM evaluations" 2>/dev/null || echo 0; }
at_least() { [ "$(evaluations "$1")" -ge "$2" ]; }
# stat DB NAME: one counter of `ercs-query --json stats`.
stat() { "$BIN/ercs-query" --db "$1" --json stats | "$PY" -c "import json,sys; print(json.load(sys.stdin)['$2'])"; }
export_csv() { "$BIN/ercs-query" --db "$1" export --csv; }
# expect_finished DB REFERENCE_DB WHAT: nothing pending or leased, no duplicate,
# the reference's evaluation count and exactly its export.
expect_finished() {
  local db=$1 ref=$2 what=$3
  local pending leased duplicates evals want
  read -r pending leased duplicates evals < <("$BIN/ercs-query" --db "$db" --json stats |
    "$PY" -c 'import json,sys; s=json.load(sys.stdin); print(s["pending"], s["leased"], s["duplicates"], s["evaluations"])') ||
    fail "$what: ercs-query stats failed on $db"
  want=$(stat "$ref" evaluations)
  [ "$pending" -eq 0 ] || fail "$what: $pending jobs still pending"
  [ "$leased" -eq 0 ] || fail "$what: $leased jobs still leased"
  [ "$duplicates" -eq 0 ] || fail "$what: $duplicates committed jobs were evaluated again"
  [ "$evals" -eq "$want" ] || fail "$what: $evals evaluations, the undisturbed run has $want"
  export_csv "$db" >"$TMP/got.csv"
  export_csv "$ref" >"$TMP/want.csv"
  cmp -s "$TMP/want.csv" "$TMP/got.csv" ||
    { diff "$TMP/want.csv" "$TMP/got.csv" | head -20; fail "$what: export differs from a plain local run"; }
}
# reference SWEEP DB: a plain local run with one worker.
reference() {
  local port
  port=$(free_port)
  timeout 300 "$BIN/ercs-master" run --sweep "$1" --db "$2" --local-workers 1 --bind "tcp://127.0.0.1:$port" \
    >>"$TMP/out/reference.log" 2>&1 &
  MASTER_PIDS+=($!)
  wait $! || fail "the local reference run of $1 failed (see $TMP/out/reference.log)"
}
# submit SCRIPT ARGS...: sbatch with our output folder; prints the job id.
submit() {
  timeout 60 sbatch --parsable -o "$TMP/out/job-%j.out" "$@" | cut -d';' -f1
}
export ERCS_BIN_DIR=$BIN

# --- 1. a sweep runs to the end ------------------------------------------------------

TINY=$SRC/tests/e2e/tiny.toml
reference "$TINY" "$TMP/reference-tiny.db"
job=$(ERCS_DB=$TMP/node/tiny.db ERCS_DB_COPY=$TMP/shared/tiny.db ERCS_DB_COPY_INTERVAL=1 ERCS_PORT=$MASTER_PORT \
  submit -N1 -n"$CPUS" "$SBATCH_SWEEP" "$TINY") || fail "sbatch refused the sweep job"
say "1. job $job: tiny sweep"
wait_until 180 "job $job to end" job_ended "$job"
expect_completed "$job"
expect_finished "$TMP/node/tiny.db" "$TMP/reference-tiny.db" "job $job"
expect_finished "$TMP/shared/tiny.db" "$TMP/reference-tiny.db" "the copy of job $job"
grep -q "master endpoint: tcp://127.0.0.1:$MASTER_PORT" "$TMP/out/job-$job.out" ||
  fail "job $job did not bind loopback on a single node"
say "1. ok: $(stat "$TMP/node/tiny.db" evaluations) evaluations, same export as a local run"

# --- 2. resubmitted after the local database is lost -------------------------------------

rm -f "$TMP/node/tiny.db" "$TMP/node/tiny.db-wal" "$TMP/node/tiny.db-shm"
job=$(ERCS_DB=$TMP/node/tiny.db ERCS_DB_COPY=$TMP/shared/tiny.db ERCS_DB_COPY_INTERVAL=1 ERCS_PORT=$MASTER_PORT \
  submit -N1 -n"$CPUS" "$SBATCH_SWEEP" "$TINY") || fail "sbatch refused the sweep job"
say "2. job $job: the same sweep, local database gone"
wait_until 180 "job $job to end" job_ended "$job"
expect_completed "$job"
grep -q "restoring .* from $TMP/shared/tiny.db" "$TMP/out/job-$job.out" || fail "job $job did not restore the copy"
grep -q "0 evaluations this run" "$TMP/out/job-$job.out" || fail "job $job evaluated again"
expect_finished "$TMP/node/tiny.db" "$TMP/reference-tiny.db" "job $job"
say "2. ok: restored from the copy, nothing evaluated again"

# --- 3. CURVE: keys from keygen, a bind beyond loopback, workers admitted by key ----------

K=$TMP/curve
mkdir -m 700 "$K"
{ "$BIN/ercs-master" keygen --out "$K/master" && "$BIN/ercs-master" keygen --out "$K/worker"; } >/dev/null ||
  fail "ercs-master keygen failed"
for f in master.key master.pub worker.key worker.pub; do [ -f "$K/$f" ] || fail "keygen did not write $K/$f"; done
[ "$(command stat -c %a "$K/master.key")" = 600 ] && [ "$(command stat -c %a "$K/worker.key")" = 600 ] ||
  fail "keygen's secret keys are not mode 0600"
# the Z85 key is the file's one line that is not a comment
z85() { grep -v '^#' "$1" | head -n1; }
WORKER_PUB=$(z85 "$K/worker.pub")
# curve_checks JOB: CURVE was used, the allowed worker joined, no secret key in the output
curve_checks() {
  local out=$TMP/out/job-$1.out
  grep -qF "key $WORKER_PUB)" "$out" || fail "job $1: no worker joined with the allowed key $WORKER_PUB"
  grep -qF "$(z85 "$K/master.key")" "$out" && fail "job $1: the master's secret key is in the job output"
  grep -qF "$(z85 "$K/worker.key")" "$out" && fail "job $1: the worker's secret key is in the job output"
  return 0
}

# 3a. the default: bind every interface, workers connect by host name,
# allow-list worker.pub
job=$(ERCS_DB=$TMP/node/curve.db ERCS_CURVE_DIR=$K ERCS_PORT=$MASTER_PORT submit -N1 -n"$CPUS" "$SBATCH_SWEEP" "$TINY") ||
  fail "sbatch refused the sweep job"
say "3a. job $job: tiny sweep over CURVE, bound to tcp://*:$MASTER_PORT"
wait_until 180 "job $job to end" job_ended "$job"
expect_completed "$job"
grep -qF "master endpoint: tcp://$(hostname):$MASTER_PORT (bound to tcp://*:$MASTER_PORT)" "$TMP/out/job-$job.out" ||
  fail "job $job did not bind every interface with CURVE"
expect_finished "$TMP/node/curve.db" "$TMP/reference-tiny.db" "job $job"
grep -qF "CURVE keys in $K, allow-list $K/worker.pub" "$TMP/out/job-$job.out" ||
  fail "job $job did not use the allow-list worker.pub"
curve_checks "$job"
say "3a. ok: CURVE sweep on every interface, same export"

# 3b. a bind on the node's own non-loopback address (if it has one: the host
# name may resolve to loopback), allow-list a workers/ folder of *.pub
ADDR=$(hostname -I 2>/dev/null | tr ' ' '\n' | grep -E '^[0-9]+(\.[0-9]+){3}$' | grep -v '^127\.' | head -n1) || true
mkdir -m 700 "$K/workers"
cp "$K/worker.pub" "$K/workers/node.pub"
if [ -n "$ADDR" ]; then
  bind=tcp://$ADDR:$MASTER_PORT
  want="master endpoint: tcp://$ADDR:$MASTER_PORT (bound to $bind)"
else
  bind="tcp://*:$MASTER_PORT"
  want="master endpoint: tcp://$(hostname):$MASTER_PORT (bound to $bind)"
fi
job=$(ERCS_DB=$TMP/node/curve2.db ERCS_CURVE_DIR=$K ERCS_BIND=$bind submit -N1 -n"$CPUS" "$SBATCH_SWEEP" "$TINY") ||
  fail "sbatch refused the sweep job"
say "3b. job $job: tiny sweep over CURVE, bound to $bind, allow-list $K/workers/"
wait_until 180 "job $job to end" job_ended "$job"
expect_completed "$job"
grep -qF "$want" "$TMP/out/job-$job.out" || fail "job $job: no line '$want'"
grep -qF "CURVE keys in $K, allow-list $K/workers" "$TMP/out/job-$job.out" ||
  fail "job $job did not use the workers/ allow-list"
expect_finished "$TMP/node/curve2.db" "$TMP/reference-tiny.db" "job $job"
curve_checks "$job"
say "3b. ok: CURVE sweep bound to $bind with a workers/ allow-list, same export"

# 3c. refusals before anything runs: a missing key file, a group-readable secret key
# expect_refused JOB TEXT: FAILED with exit code 2, TEXT in the job output, no database
expect_refused() {
  wait_until 120 "job $1 to end" job_ended "$1"
  [ "$(job_state "$1")" = FAILED ] && [ "$(job_field "$1" ExitCode)" = 2:0 ] ||
    fail "job $1 ended $(job_state "$1") $(job_field "$1" ExitCode), want FAILED 2:0"
  grep -qF "$2" "$TMP/out/job-$1.out" || fail "job $1 did not say '$2': $(tail -3 "$TMP/out/job-$1.out")"
}
K2=$TMP/curve-incomplete
mkdir -m 700 "$K2"
cp -p "$K/master.key" "$K/master.pub" "$K/worker.pub" "$K2/"
job=$(ERCS_DB=$TMP/node/refused.db ERCS_CURVE_DIR=$K2 submit -N1 -n1 "$SBATCH_SWEEP" "$TINY") ||
  fail "sbatch refused the sweep job"
expect_refused "$job" "missing CURVE key file $K2/worker.key"
cp -p "$K/worker.key" "$K2/" && chmod 640 "$K2/worker.key"
job2=$(ERCS_DB=$TMP/node/refused.db ERCS_CURVE_DIR=$K2 submit -N1 -n1 "$SBATCH_SWEEP" "$TINY") ||
  fail "sbatch refused the sweep job"
expect_refused "$job2" "CURVE secret key $K2/worker.key has mode 640, readable by group or others"
[ ! -e "$TMP/node/refused.db" ] || fail "a refused job created its database"
say "3c. ok: a missing and a group-readable key are refused (jobs $job, $job2: FAILED 2:0)"

# --- 4. requeued, more workers, self-requeued at the "time limit" -------------------------

# tiny.toml with ten times longer simulations, so that the sweep runs long
# enough to be interrupted twice
SLOW=$TMP/tiny-requeue.toml
sed -e 's/^name = "tiny"/name = "tiny-requeue"/' -e 's/^locomotion_seconds = 4$/locomotion_seconds = 40/' \
  -e 's/^rotation_seconds = 2$/rotation_seconds = 20/' "$TINY" >"$SLOW"
grep -q '^rotation_seconds = 20$' "$SLOW" || fail "could not derive the slow sweep from $TINY"
reference "$SLOW" "$TMP/reference-slow.db"
total=$(stat "$TMP/reference-slow.db" evaluations)
DB=$TMP/node/slow.db
job=$(ERCS_DB=$DB ERCS_PORT=$MASTER_PORT submit -N1 -n"$CPUS" "$SBATCH_SWEEP" "$SLOW") ||
  fail "sbatch refused the sweep job"
say "4. job $job: slow sweep of $total evaluations"
wait_until 120 "10 evaluations in $DB" at_least "$DB" 10
scontrol requeue "$job" || fail "scontrol requeue $job failed"
first=$(evaluations "$DB")
[ "$first" -lt "$total" ] || fail "the sweep finished before the requeue; make it slower"
say "4. requeued after $first of $total evaluations"
wait_until 60 "job $job to leave RUNNING after the requeue" bash -c "! scontrol show job $job -o | grep -q JobState=RUNNING"
wait_until 240 "requeued job $job to run again" job_running "$job"
[ "$(job_field "$job" Restarts)" -ge 1 ] || fail "job $job runs again but Restarts is $(job_field "$job" Restarts)"
adder=$(ERCS_MASTER_JOB=$job ERCS_WATCH_INTERVAL=2 submit -N1 -n1 "$SBATCH_ADD" "tcp://127.0.0.1:$MASTER_PORT") ||
  fail "sbatch refused the add-workers job"
say "4. job $job runs again; job $adder adds a worker"
# docs/cluster.md: query a running sweep from a step on the master's node
timeout 60 srun --jobid="$job" --overlap -N1 -n1 "$BIN/ercs-query" --db "$DB" experiments >"$TMP/out/query.txt" 2>&1 ||
  fail "ercs-query in a step of the running job failed: $(cat "$TMP/out/query.txt")"
grep -q "starfish-0" "$TMP/out/query.txt" || fail "ercs-query experiments printed: $(cat "$TMP/out/query.txt")"
# the added worker must have joined before the time-limit signal below, or
# the master may be gone before it connects (it then never hears a Bye)
adder_joined() {
  local pid
  pid=$(sed -n 's/.*worker [^ ]*:\([0-9]*\) connecting to.*/\1/p' "$TMP/out/job-$adder.out" 2>/dev/null | tail -n1)
  [ -n "$pid" ] && grep -q "worker [^ ]*:$pid joined" "$TMP/out/job-$job.out"
}
wait_until 120 "job $adder's worker to join the master of job $job" adder_joined
second=$((first + (total - first) / 3))
wait_until 120 "$second evaluations in $DB" at_least "$DB" "$second"
scancel --batch --signal=USR1 "$job" || fail "could not signal job $job"
now=$(evaluations "$DB")
[ "$now" -lt "$total" ] || fail "the sweep finished before the time-limit signal; make it slower"
say "4. USR1 (time limit) after $now of $total evaluations"
wait_until 60 "job $job to requeue itself" bash -c "[ \"\$(scontrol show job $job -o | sed -n 's/.*Restarts=\([0-9]*\).*/\1/p')\" -ge 2 ]"
wait_until 240 "job $job to end" job_ended "$job"
expect_completed "$job"
expect_finished "$DB" "$TMP/reference-slow.db" "job $job"
[ "$(grep -c 'resuming' "$TMP/out/job-$job.out")" -ge 2 ] || fail "job $job did not resume twice"
grep -q "requeueing job $job" "$TMP/out/job-$job.out" || fail "job $job did not requeue itself"
wait_until 60 "add-workers job $adder to end" job_ended "$adder"
expect_completed "$adder"
grep -q "connecting to tcp://127.0.0.1:$MASTER_PORT" "$TMP/out/job-$adder.out" || fail "job $adder's worker did not connect"
grep -q "master said bye" "$TMP/out/job-$adder.out" || fail "job $adder's worker never heard the master"
say "4. ok: requeued twice, $(stat "$DB" evaluations) evaluations, 0 duplicates, same export"

# --- 5. workers for a sweep job that has ended ---------------------------------------------

adder=$(ERCS_MASTER_JOB=$job ERCS_WATCH_INTERVAL=2 submit -N1 -n1 "$SBATCH_ADD" "tcp://127.0.0.1:$MASTER_PORT") ||
  fail "sbatch refused the add-workers job"
wait_until 90 "add-workers job $adder to stop by itself" job_ended "$adder"
expect_completed "$adder"
grep -q "sweep job $job is COMPLETED" "$TMP/out/job-$adder.out" || fail "job $adder did not notice the sweep job ended"
say "5. ok: job $adder stopped its workers once job $job had ended"

say "all ok"
