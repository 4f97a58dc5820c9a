#!/usr/bin/env bash
# More workers for a running ERCS sweep, from another allocation: one worker
# per allocated CPU on every node, connecting to the master's endpoint (printed
# as "master endpoint: ..." in the sweep job's output). See docs/cluster.md.
#
#   sbatch [-N NODES] [-n CPUS] deploy/slurm/ercs-add-workers.sbatch tcp://HOST:PORT
#
# The workers leave when the master says bye (the sweep finished or its job
# stopped); this job then ends with status 0. Workers that never reach the
# master keep retrying, so give the job a time limit, or set ERCS_MASTER_JOB:
# the job stops its workers once that job is no longer pending or running.
#
# Environment (all optional):
#   ERCS_MASTER_ENDPOINT    the endpoint, instead of the argument
#   ERCS_MASTER_JOB         job id of the sweep job to watch (see above)
#   ERCS_WATCH_INTERVAL     seconds between looks at that job (30)
#   ERCS_BIN_DIR            folder with ercs-worker (default: PATH)
#   ERCS_WORKERS            number of workers (default: all allocated CPUs)
#   ERCS_CURVE_DIR          CURVE keys, the folder of ercs-sweep.sbatch: the
#                           workers use master.pub and worker.key (whose
#                           public half, worker.pub or a copy in workers/, must
#                           be in the master's allow-list)
#   ERCS_WORKER_ARGS        extra ercs-worker arguments
#
# A master bound to tcp://127.0.0.1 (a single-node sweep without CURVE) is
# reachable only from its own node; a master with CURVE (ERCS_CURVE_DIR) needs
# the same ERCS_CURVE_DIR here.
#
#SBATCH --job-name=ercs-workers
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=ercs-workers-%j.out
set -uo pipefail

say() { echo "ercs-add-workers.sbatch [$(date '+%F %T')] $*"; }
refuse() { say "error: $*" >&2; exit 2; }

[ -n "${SLURM_JOB_ID:-}" ] || refuse "not in a Slurm job; submit me with sbatch"
endpoint=${1:-${ERCS_MASTER_ENDPOINT:-}}
[[ $endpoint == tcp://?*:[0-9]* ]] ||
  refuse "usage: sbatch ercs-add-workers.sbatch tcp://HOST:PORT (or set ERCS_MASTER_ENDPOINT); got '$endpoint'"

bin=${ERCS_BIN_DIR:-}
if [ -z "$bin" ]; then
  w=$(command -v ercs-worker) || refuse "ercs-worker not in PATH; set ERCS_BIN_DIR"
  bin=$(dirname "$w")
fi
worker_bin=$bin/ercs-worker
[ -x "$worker_bin" ] || refuse "no executable $worker_bin"

worker_curve=()
if [ -n "${ERCS_CURVE_DIR:-}" ]; then
  [ -d "$ERCS_CURVE_DIR" ] || refuse "ERCS_CURVE_DIR $ERCS_CURVE_DIR is not a folder"
  for f in master.pub worker.key; do
    [ -r "$ERCS_CURVE_DIR/$f" ] ||
      refuse "missing CURVE key file $ERCS_CURVE_DIR/$f (the keys of the sweep job: ercs-master keygen --out $ERCS_CURVE_DIR/master; ercs-master keygen --out $ERCS_CURVE_DIR/worker)"
  done
  mode=$(stat -L -c %a "$ERCS_CURVE_DIR/worker.key") || refuse "cannot stat $ERCS_CURVE_DIR/worker.key"
  [ $((8#$mode & 8#077)) -eq 0 ] ||
    refuse "CURVE secret key $ERCS_CURVE_DIR/worker.key has mode $mode, readable by group or others; chmod 600 $ERCS_CURVE_DIR/worker.key"
  worker_curve=(--curve-server-key "$ERCS_CURVE_DIR/master.pub" --curve-secret-key "$ERCS_CURVE_DIR/worker.key")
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
read -ra worker_extra <<<"${ERCS_WORKER_ARGS:-}"

say "job $SLURM_JOB_ID: $workers worker(s) on ${SLURM_JOB_NUM_NODES:-1} node(s) for $endpoint"

# Same worker loop as ercs-sweep.sbatch: restart crashed workers, not those
# that left cleanly (0) or cannot start (2, 126, 127).
# shellcheck disable=SC2016
loop='while :; do "$@"; rc=$?; case $rc in 0|2|126|127) exit $rc;; esac;
  echo "ercs-worker on $(hostname) exited with $rc; restarting in 5 s" >&2; sleep 5; done'
srun --exact --ntasks="$workers" --cpus-per-task=1 --kill-on-bad-exit=0 --job-name=ercs-workers \
  bash -c "$loop" ercs-worker "$worker_bin" serve --connect "$endpoint" "${worker_curve[@]}" "${worker_extra[@]}" &
step=$!
trap 'kill -TERM "$step" 2>/dev/null' TERM

master_gone() {
  [ -n "${ERCS_MASTER_JOB:-}" ] || return 1
  local state
  state=$(squeue -h -j "$ERCS_MASTER_JOB" -o %T 2>/dev/null | head -n1)
  case $state in
    PENDING | RUNNING | CONFIGURING | REQUEUED | REQUEUE_HOLD | RESIZING | SUSPENDED) return 1 ;;
    "")
      # squeue forgets a job some minutes after it ended; scontrol may still know
      state=$(scontrol show job "$ERCS_MASTER_JOB" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
      case $state in PENDING | RUNNING | CONFIGURING | REQUEUED | SUSPENDED) return 1 ;; esac ;;
  esac
  say "sweep job $ERCS_MASTER_JOB is ${state:-gone}: stopping the workers"
  return 0
}

# Wake on the step's end or every ERCS_WATCH_INTERVAL seconds to look at the
# sweep job; `sleep & wait` keeps SIGTERM handled at once.
rc=
while [ -z "$rc" ]; do
  sleep "${ERCS_WATCH_INTERVAL:-30}" &
  nap=$!
  wait -n -p done_pid "$step" "$nap" 2>/dev/null
  status=$?
  kill "$nap" 2>/dev/null
  if [ "${done_pid:-}" = "$step" ]; then
    rc=$status
  elif ! kill -0 "$step" 2>/dev/null; then
    wait "$step" 2>/dev/null
    rc=$?
  elif master_gone; then
    kill -TERM "$step" 2>/dev/null
    for _ in $(seq 1 30); do kill -0 "$step" 2>/dev/null || break; sleep 1; done
    kill -KILL "$step" 2>/dev/null
    wait "$step" 2>/dev/null
    rc=0
  fi
  unset done_pid
done
say "workers stopped (step status $rc)"
# Workers stopped by us or by the master's bye are a normal end.
case $rc in 0 | 143 | 15 | 137 | 9) exit 0 ;; *) exit "$rc" ;; esac
