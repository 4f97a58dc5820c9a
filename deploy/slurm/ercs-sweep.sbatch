#!/usr/bin/env bash
# One ERCS sweep on a Slurm allocation: the master runs in this batch script
# (so on the first node of the allocation; not as a step, since the batch
# script is what a requeue runs again and its status is the job's) and one
# worker per allocated CPU runs on every node, as one `srun` job step.
# See docs/cluster.md.
#
#   sbatch [-N NODES] [-n CPUS | --ntasks-per-node=CPUS] [-t TIME] \
#       deploy/slurm/ercs-sweep.sbatch SWEEP.toml [DB]
#
# Check before you submit, so that a typo does not cost a trip through the
# queue (exit 0, or 2 with file:line:field; nothing is written):
#
#   ercs-master check --sweep SWEEP.toml [--db DB]
#
# or submit with deploy/slurm/ercs-submit.sh SWEEP.toml [DB] [-- SBATCH-ARGS],
# which runs that check and then sbatch.
#
# Resuming: a requeued job (preemption, node failure, `scontrol requeue`) runs
# this script again and the master resumes the sweep from the database, as
# does resubmitting the same command. Committed results are never evaluated
# again. Slurm holds a requeued job for about two minutes before it can start
# again (squeue shows reason BeginTime). A requeued or restarted run
# (SLURM_RESTART_COUNT > 0) passes --resume to the master, which then refuses
# a database that does not hold the sweep instead of starting an empty one.
# A requeue makes Slurm print "srun: error: ...: Terminated" and "slurmstepd:
# ... CANCELLED" for the worker step: that is the expected stop, and the
# script says so in its own words. Near the time limit (--signal below) the script stops the master and
# requeues its own job, so a sweep longer than the partition's limit goes on.
#
# The database must live on the MASTER NODE'S LOCAL DISK: SQLite's WAL mode
# needs shared memory and POSIX locks that network filesystems (NFS, Lustre,
# GPFS, BeeGFS, CIFS, ...) do not provide reliably; a WAL database there can be
# corrupted. The script refuses a database on such a filesystem. Since a
# requeued job may land on another node, set ERCS_DB_COPY to a path on shared
# storage: the script keeps a consistent copy there and restores it when the
# local database is missing (or older).
#
# Environment (all optional):
#   ERCS_DB                 database path (or the 2nd argument); default
#                           /var/tmp/ercs-$USER/<sweep file name>.db
#   ERCS_DB_COPY            shared-storage copy of the database (see above)
#   ERCS_DB_COPY_INTERVAL   seconds between copies while the sweep runs (300)
#   ERCS_BIN_DIR            folder with ercs-master and ercs-worker (default: PATH)
#   ERCS_PORT               master port (default 20000 + job id % 20000: stable
#                           across requeues, unlikely to collide on a shared node)
#   ERCS_WORKERS            number of workers (default: all allocated CPUs)
#   ERCS_CURVE_DIR          a private folder (mode 0700, on storage every node
#                           sees at the same path, e.g. the home directory)
#                           holding the CURVE keys made once with
#                             ercs-master keygen --out $ERCS_CURVE_DIR/master
#                             ercs-master keygen --out $ERCS_CURVE_DIR/worker
#                           i.e. master.key, master.pub, worker.key, worker.pub.
#                           The master's allow-list is the folder
#                           $ERCS_CURVE_DIR/workers/ (every *.pub in it) if it
#                           exists, else the file worker.pub. With it the master
#                           binds every interface, admits only those workers,
#                           and all traffic is encrypted.
#   ERCS_BIND               endpoint to bind, overriding the rules below
#   ERCS_MASTER_HOST        host name workers connect to (default: `hostname`)
#   ERCS_ENDPOINT_FILE      file to write the workers' endpoint into
#   ERCS_MASTER_ARGS        extra ercs-master arguments (e.g. "--job-deadline 600")
#   ERCS_WORKER_ARGS        extra ercs-worker arguments (e.g. "--capacity 2")
#   ERCS_SELF_REQUEUE       0 disables requeueing at the time limit (default 1)
#
# Endpoints: a single-node allocation without ERCS_CURVE_DIR binds
# tcp://127.0.0.1:PORT (nothing outside the node can connect). A multi-node
# allocation needs ERCS_CURVE_DIR (the master refuses other binds without
# CURVE): the master binds tcp://*:PORT and the workers connect to
# tcp://<first node's host name>:PORT. With ERCS_BIND on one address
# (tcp://10.1.2.3:PORT) the workers connect to that address unless
# ERCS_MASTER_HOST says otherwise.
#
# Exit status: the master's: 0 the sweep finished, 1 failed, 2 refused,
# 130 interrupted (resumable).
#
#SBATCH --job-name=ercs-sweep
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=ercs-sweep-%j.out
#SBATCH --signal=B:USR1@180
set -uo pipefail

say() { echo "ercs-sweep.sbatch [$(date '+%F %T')] $*"; }
refuse() { say "error: $*" >&2; exit 2; }

[ -n "${SLURM_JOB_ID:-}" ] || refuse "not in a Slurm job; submit me with sbatch"
[ $# -ge 1 ] && [ $# -le 2 ] || refuse "usage: sbatch ercs-sweep.sbatch SWEEP.toml [DB]"
sweep=$1
[ -r "$sweep" ] || refuse "cannot read sweep file '$sweep'"
sweep=$(realpath "$sweep")

bin=${ERCS_BIN_DIR:-}
if [ -z "$bin" ]; then
  m=$(command -v ercs-master) || refuse "ercs-master not in PATH; set ERCS_BIN_DIR"
  bin=$(dirname "$m")
fi
master_bin=$bin/ercs-master
worker_bin=$bin/ercs-worker
[ -x "$master_bin" ] || refuse "no executable $master_bin"
[ -x "$worker_bin" ] || refuse "no executable $worker_bin"

db=${2:-${ERCS_DB:-/var/tmp/ercs-${USER:-$(id -un)}/$(basename "$sweep" .toml).db}}
mkdir -p "$(dirname "$db")" || refuse "cannot create the folder of $db"
db=$(realpath -m "$db")
fs=$(stat -f -c %T "$(dirname "$db")" 2>/dev/null || echo unknown)
case $fs in
  nfs* | lustre | gpfs | beegfs | cifs | smb* | ceph | fuse* | afs | 9p | glusterfs | panfs)
    refuse "database $db is on a $fs filesystem; SQLite WAL needs a local disk (use ERCS_DB_COPY for shared storage)" ;;
esac

# --- the database copy on shared storage --------------------------------------

copy=${ERCS_DB_COPY:-}
evaluations() { sqlite3 -readonly "$1" "SELECT count(*) FROM evaluations" 2>/dev/null || echo -1; }
# A consistent snapshot even while the master writes (one read transaction).
# save_copy [TMP]: VACUUM INTO TMP (default COPY.tmp), then renamed over COPY.
# VACUUM INTO refuses a target that exists, and a copier stopped mid-copy
# leaves its partial file (or a sqlite3 still writing it): the final copy
# uses a name of its own.
save_copy() {
  local tmp=${1:-$copy.tmp}
  rm -f "$tmp"
  sqlite3 "file:$db?mode=ro" "VACUUM INTO '$tmp'" 2>/dev/null && mv -f "$tmp" "$copy" ||
    { rm -f "$tmp"; say "warning: could not copy $db to $copy"; return 1; }
}
if [ -n "$copy" ]; then
  command -v sqlite3 >/dev/null || refuse "ERCS_DB_COPY needs the sqlite3 command"
  case $db$copy in *"'"*) refuse "ERCS_DB and ERCS_DB_COPY must not contain a quote" ;; esac
  mkdir -p "$(dirname "$copy")" || refuse "cannot create the folder of $copy"
  if [ -f "$copy" ] && { [ ! -f "$db" ] || [ "$(evaluations "$copy")" -gt "$(evaluations "$db")" ]; }; then
    # the local file (if any) is older: replace it, WAL and shared memory too,
    # unless a master holds it (its writer lock is an flock on DB.lock)
    if [ -f "$db.lock" ] && command -v flock >/dev/null && ! flock -n "$db.lock" true; then
      refuse "database $db is in use by another master"
    fi
    say "restoring $db from $copy ($(evaluations "$copy") evaluations)"
    cp -f "$copy" "$db.restore" && rm -f "$db-wal" "$db-shm" && mv -f "$db.restore" "$db" ||
      refuse "could not restore $db from $copy"
  fi
fi

# --- endpoints -----------------------------------------------------------------

port=${ERCS_PORT:-$((20000 + SLURM_JOB_ID % 20000))}
nodes=${SLURM_JOB_NUM_NODES:-${SLURM_NNODES:-1}}
master_host=${ERCS_MASTER_HOST:-$(hostname)}
# connect_to BIND: the endpoint workers connect to for a bound endpoint. A
# wildcard bind (*, 0.0.0.0, [::]) or an interface name is reached by the
# master's host name (ERCS_MASTER_HOST); a bind on one IP address by that
# address (a loopback one always, another unless ERCS_MASTER_HOST is set).
connect_to() {
  local host=${1#tcp://}
  host=${host%:*}
  if [[ $host == 127.* ]]; then
    echo "$1"
  elif [ -z "${ERCS_MASTER_HOST:-}" ] && [ "$host" != 0.0.0.0 ] &&
    { [[ $host =~ ^[0-9]+(\.[0-9]+){3}$ ]] || { [[ $host == \[*\] ]] && [ "$host" != "[::]" ]; }; }; then
    echo "tcp://$host:${1##*:}"
  else
    echo "tcp://$master_host:${1##*:}"
  fi
}
# private_key FILE: a secret key only its owner can read (the binaries refuse others)
private_key() {
  local mode
  mode=$(stat -L -c %a "$1" 2>/dev/null) || refuse "cannot stat $1"
  [ $((8#$mode & 8#077)) -eq 0 ] ||
    refuse "CURVE secret key $1 has mode $mode, readable by group or others; chmod 600 $1"
}
master_curve=()
worker_curve=()
if [ -n "${ERCS_CURVE_DIR:-}" ]; then
  [ -d "$ERCS_CURVE_DIR" ] || refuse "ERCS_CURVE_DIR $ERCS_CURVE_DIR is not a folder"
  # the allow-list: every *.pub in workers/ if there is such a folder, else worker.pub
  allow=$ERCS_CURVE_DIR/worker.pub
  [ -d "$ERCS_CURVE_DIR/workers" ] && allow=$ERCS_CURVE_DIR/workers
  for f in "$ERCS_CURVE_DIR/master.key" "$ERCS_CURVE_DIR/master.pub" "$ERCS_CURVE_DIR/worker.key" "$allow"; do
    [ -r "$f" ] || refuse "missing CURVE key file $f (make the keys once with: ercs-master keygen --out $ERCS_CURVE_DIR/master; ercs-master keygen --out $ERCS_CURVE_DIR/worker)"
  done
  if [ -d "$allow" ]; then
    compgen -G "$allow/*.pub" >/dev/null || refuse "the allow-list folder $allow has no *.pub file"
  fi
  private_key "$ERCS_CURVE_DIR/master.key"
  private_key "$ERCS_CURVE_DIR/worker.key"
  master_curve=(--curve-secret-key "$ERCS_CURVE_DIR/master.key" --curve-allow "$allow")
  worker_curve=(--curve-server-key "$ERCS_CURVE_DIR/master.pub" --curve-secret-key "$ERCS_CURVE_DIR/worker.key")
  bind=${ERCS_BIND:-tcp://*:$port}
  connect=$(connect_to "$bind")
elif [ -n "${ERCS_BIND:-}" ]; then
  bind=$ERCS_BIND
  connect=$(connect_to "$bind")
elif [ "$nodes" -eq 1 ]; then
  bind=tcp://127.0.0.1:$port
  connect=$bind
else
  refuse "a $nodes-node allocation needs ERCS_CURVE_DIR: workers on other nodes reach the master only over CURVE"
fi

# One worker per allocated CPU: SLURM_JOB_CPUS_PER_NODE reads like "4(x2),8".
cpus=0
IFS=, read -ra groups <<<"${SLURM_JOB_CPUS_PER_NODE:-1}"
for g in "${groups[@]}"; do
  if [[ $g =~ ^([0-9]+)\(x([0-9]+)\)$ ]]; then
    cpus=$((cpus + BASH_REMATCH[1] * BASH_REMATCH[2]))
  elif [[ $g =~ ^[0-9]+$ ]]; then
    cpus=$((cpus + g))
  fi
done
workers=${ERCS_WORKERS:-$((cpus > 0 ? cpus : 1))}

read -ra master_extra <<<"${ERCS_MASTER_ARGS:-}"
read -ra worker_extra <<<"${ERCS_WORKER_ARGS:-}"

# A requeued or restarted job only ever resumes: --resume refuses a database
# without this sweep (a wrong path, a lost disk) instead of starting anew.
resume=()
if [ "${SLURM_RESTART_COUNT:-0}" -gt 0 ]; then
  resume=(--resume)
fi

say "job $SLURM_JOB_ID (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): sweep $sweep, database $db"
say "master endpoint: $connect (bound to $bind); $workers worker(s) on $nodes node(s)"
[ ${#master_curve[@]} -gt 0 ] && say "CURVE keys in $ERCS_CURVE_DIR, allow-list $allow"
[ -n "${ERCS_ENDPOINT_FILE:-}" ] && echo "$connect" >"$ERCS_ENDPOINT_FILE"

# --- run -----------------------------------------------------------------------

"$master_bin" run --sweep "$sweep" --db "$db" --bind "$bind" "${resume[@]}" "${master_curve[@]}" "${master_extra[@]}" &
master=$!

# A worker that crashes, or exits 3 after an evaluation passed its time
# limit (a hung simulation cannot be stopped), is started again (after a
# pause); one that leaves cleanly (exit 0: the master said bye, or refused
# its physics) or cannot start (2, 126, 127) is not.
# Slurm signals every process of the step, so SIGTERM reaches the workers.
# shellcheck disable=SC2016
loop='while :; do "$@"; rc=$?; case $rc in 0|2|126|127) exit $rc;; esac;
  echo "ercs-worker on $(hostname) exited with $rc; restarting in 5 s" >&2; sleep 5; done'
srun --exact --ntasks="$workers" --cpus-per-task=1 --kill-on-bad-exit=0 --job-name=ercs-workers \
  bash -c "$loop" ercs-worker "$worker_bin" serve --connect "$connect" "${worker_curve[@]}" "${worker_extra[@]}" &
step=$!

copier=
if [ -n "$copy" ]; then
  (
    while sleep "${ERCS_DB_COPY_INTERVAL:-300}"; do [ -f "$db" ] && save_copy; done
  ) &
  copier=$!
fi

# Near the time limit Slurm sends USR1 to this script (--signal=B:USR1@180):
# stop the master, then ask Slurm to requeue this job, which resumes.
requeue=0
on_usr1() {
  say "time limit near: stopping the master and requeueing job $SLURM_JOB_ID"
  requeue=1
  kill -TERM "$master" 2>/dev/null
}
[ "${ERCS_SELF_REQUEUE:-1}" = 1 ] && trap on_usr1 USR1
# On cancel or requeue Slurm sends SIGTERM to every process of the job; wait
# for the master to close the database cleanly (within KillWait).
trap 'say "terminated (a cancel or a requeue): waiting for the master; on a requeue Slurm reports the worker step as Terminated/CANCELLED below, which is expected, and the sweep resumes when the job starts again"; kill -TERM "$master" 2>/dev/null; requeue=-1' TERM

# `wait` returns early when a trapped signal arrives: wait again until the
# master has really exited.
while :; do
  wait "$master"
  rc=$?
  kill -0 "$master" 2>/dev/null || break
done
say "master exited with status $rc"

# The master's bye ends the workers; stragglers (those that were reconnecting)
# have nothing left to do and are stopped.
for _ in $(seq 1 25); do kill -0 "$step" 2>/dev/null || break; sleep 0.2; done
if kill -0 "$step" 2>/dev/null; then
  kill -TERM "$step" 2>/dev/null
  for _ in $(seq 1 30); do kill -0 "$step" 2>/dev/null || break; sleep 1; done
  kill -KILL "$step" 2>/dev/null
fi
wait "$step" 2>/dev/null
if [ -n "$copier" ]; then
  kill "$copier" 2>/dev/null
  wait "$copier" 2>/dev/null
  save_copy "$copy.final" && say "database copied to $copy"
fi

if [ "$requeue" = 1 ] && [ "$rc" -eq 130 ]; then
  scontrol requeue "$SLURM_JOB_ID" &&
    say "requeued: Slurm now stops this job (its worker step is reported as Terminated/CANCELLED: expected) and starts it again after its hold of about two minutes" &&
    sleep 600
  say "error: scontrol requeue $SLURM_JOB_ID failed; resubmit to resume"
fi
exit "$rc"
