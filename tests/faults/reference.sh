#!/usr/bin/env bash
# Fixture of the faults suite: reference.sh NAME [WORKERS] makes the
# fault-free run of tests/faults/NAME.toml that the cases compare with
# (WORKERS local workers, default 1, no faults), into
# $ERCS_FAULTS_REFERENCE_DIR/NAME.db and NAME.csv. Made once per ctest run;
# the cases only read it.
FAULTS_SWEEP=$(dirname "$0")/${1:?usage: reference.sh SWEEP_NAME [WORKERS]}.toml
source "$(dirname "$0")/lib.sh"
dir=${ERCS_FAULTS_REFERENCE_DIR:?ERCS_FAULTS_REFERENCE_DIR must name the reference folder}
mkdir -p "$dir"
make_reference "$dir" "${2:-1}"
db=$dir/$1.db
integrity_ok "$db"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "the fault-free run quarantined a job"
[ "$(stat "$db" requeued)" -eq 0 ] || fail "the fault-free run requeued a job"
echo "ok: reference $1 with $(stat "$db" evaluations) evaluations, $(($(wc -l <"$dir/$1.csv") - 1)) rows"
