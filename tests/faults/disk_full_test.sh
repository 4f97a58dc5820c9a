#!/usr/bin/env bash
# Disk full: the ledger lives on a small tmpfs, which a dd file fills up
# after some results. The master's next commit fails; it stops with a clear
# message naming the cause and exit status 1; the database stays intact
# (integrity_check ok with the fill file still there); after the file is
# removed a resumed run finishes with the fault-free export, every job
# evaluated once.
source "$(dirname "$0")/lib.sh"
need_root "mount -t tmpfs"
use_reference
total=$(stat "$REF_DB" evaluations)
disk=$TMP/disk
mkdir "$disk"
mount -t tmpfs -o size=32m,mode=0700 ercs-faults-disk "$disk" || fail "cannot mount a tmpfs on $disk"
on_exit "umount -l '$disk'"
db=$disk/full.db

start_sweep "$db" 2
wait_until 60 "a third of the results" evaluations_at_least "$db" $((total / 3))
# fill every free block (dd ends with "No space left on device")
dd if=/dev/zero of="$disk/fill" bs=64k 2>"$TMP/dd.log" && fail "dd filled 32 MiB without running out of space"
grep -q "No space left on device" "$TMP/dd.log" || fail "dd failed for another reason: $(cat "$TMP/dd.log")"
wait_exit "$MASTER" 120
[ "$RC" -eq 1 ] || fail "the master exited with $RC on a full disk, expected 1"
grep -E "master stopped: .*database or disk is full" "$TMP/master.log" ||
  fail "no clear disk-full message: $(grep -E 'error|critical' "$TMP/master.log" | tail -5)"
grep -qF "the database is intact; fix the cause and run again to resume" "$TMP/master.log" ||
  fail "the master did not say how to go on"
integrity_ok "$db"
committed=$(stat "$db" evaluations)
[ "$committed" -lt "$total" ] || fail "the sweep finished before the disk was full"
echo "master stopped on the full disk after $committed of $total results"

rm "$disk/fill"
run_sweep "$db" 2 || fail "the resumed run failed"
[ "$(grep -c "experiments, resuming" "$TMP/master.log")" -eq 1 ] || fail "the second run did not resume"
finish_against_reference "$db"
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "$(stat "$db" evaluations) evaluations, expected $total"
[ "$(stat "$db" duplicates)" -eq 0 ] || fail "a committed job was evaluated again"
echo "ok: stopped cleanly on a full disk after $committed results, intact, resumed to the same export"
