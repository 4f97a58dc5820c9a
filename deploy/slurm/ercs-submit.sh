#!/usr/bin/env bash
# Checks a sweep file (and the morphology files it names, and the database if
# given) with `ercs-master check`, then submits ercs-sweep.sbatch for it. A
# typo is reported here, at once, with file, line and field, instead of in
# ercs-sweep-<id>.out after a trip through the queue.
#
#   deploy/slurm/ercs-submit.sh SWEEP.toml [DB] [-- SBATCH-ARGS...]
#   e.g. deploy/slurm/ercs-submit.sh deploy/sweeps/paper.toml -- -N1 --exclusive -t 2:00:00
#
# ERCS_BIN_DIR (or PATH) must hold ercs-master, as for the batch script.
# Exit status: 2 when the check refuses (nothing submitted), else sbatch's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
usage() { echo "usage: $0 SWEEP.toml [DB] [-- SBATCH-ARGS...]" >&2; exit 2; }
[ $# -ge 1 ] || usage
sweep=$1
shift
db=
if [ $# -ge 1 ] && [ "$1" != "--" ]; then
  db=$1
  shift
fi
if [ $# -ge 1 ]; then
  [ "$1" = "--" ] || usage
  shift
fi
master=${ERCS_BIN_DIR:+$ERCS_BIN_DIR/}ercs-master
command -v "$master" >/dev/null || { echo "$0: $master not found; set ERCS_BIN_DIR" >&2; exit 2; }
check=(--sweep "$sweep")
[ -n "$db" ] && check+=(--db "$db")
"$master" check "${check[@]}" || exit 2
args=("$sweep")
[ -n "$db" ] && args+=("$db")
exec sbatch "$@" "$here/ercs-sweep.sbatch" "${args[@]}"
