#!/usr/bin/env bash
# Network partition: the master in one network namespace, two workers in
# another (a veth pair between them, CURVE because the bind is not
# loopback, as in tests/multihost). An iptables DROP on the workers' side
# cuts them off for 30 s mid-sweep:
#  - meanwhile the master declares them dead (heartbeat silence or a dropped
#    connection) and requeues the jobs they held; a third worker on the
#    master's side finishes exactly those jobs and leaves (SIGTERM, Bye);
#  - after the DROP is lifted the two workers come back by themselves (same
#    pids, a fresh Hello each) and finish the sweep.
# At most the leases outstanding at the cut are run twice: duplicates <= the
# number of leases the partition cost (requeue events during the cut). The
# export equals the fault-free run's and integrity_check is ok.
#
# Needs root (ip netns, iptables): skipped without it.
source "$(dirname "$0")/lib.sh"
need_root "ip netns and iptables"
need_tool ip iproute2
need_tool iptables iptables
use_reference
total=$(stat "$REF_DB" evaluations)
cut_s=30

# --- two hosts: the master's namespace and the workers', one veth pair -------
suffix=$(od -An -N3 -tx1 /dev/urandom | tr -d ' \n')
net=10.$((100 + RANDOM % 150)).$((RANDOM % 250))
ns_m=ercs-fm-$suffix ns_w=ercs-fw-$suffix
for ns in "$ns_m" "$ns_w"; do
  ip netns add "$ns"
  on_exit "ip netns del $ns"
  # anything still running in it was started by this case
  on_exit "for p in \$(ip netns pids $ns); do kill -9 \$p; done"
  ip -n "$ns" link set lo up
done
ip link add eth0 netns "$ns_m" type veth peer name eth0 netns "$ns_w"
ip -n "$ns_m" addr add "$net.1/24" dev eth0
ip -n "$ns_w" addr add "$net.2/24" dev eth0
ip -n "$ns_m" link set eth0 up
ip -n "$ns_w" link set eth0 up
endpoint=tcp://$net.1:5555

umask 077
mkdir "$TMP/keys" "$TMP/allow"
for k in master worker; do "$BIN/ercs-master" keygen --out "$TMP/keys/$k" >/dev/null; done
cp "$TMP/keys/worker.pub" "$TMP/allow/"
keys=(--curve-server-key "$TMP/keys/master.pub" --curve-secret-key "$TMP/keys/worker.key")

db=$TMP/partition.db
ip netns exec "$ns_m" "$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "$endpoint" \
  --curve-secret-key "$TMP/keys/master.key" --curve-allow "$TMP/allow" >"$TMP/master.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
wait_until 30 "the master to listen on $endpoint" grep -qF "listening on $endpoint" "$TMP/master.log"
workers=()
for i in 1 2; do
  ip netns exec "$ns_w" "$BIN/ercs-worker" serve --connect "$endpoint" "${keys[@]}" >"$TMP/worker$i.log" 2>&1 &
  workers+=($!)
  PIDS+=($!)
done
wait_until 60 "a quarter of the results" evaluations_at_least "$db" $((total / 4))
wait_until 30 "a lease outstanding" eval '[ "$(sql "$db" "SELECT count(*) FROM jobs WHERE state = 1")" -ge 1 ]'

# --- the cut ---------------------------------------------------------------
last_event=$(sql "$db" "SELECT coalesce(max(id), 0) FROM events")
cut_at=$SECONDS
ip netns exec "$ns_w" iptables -I INPUT -i eth0 -j DROP
ip netns exec "$ns_w" iptables -I OUTPUT -o eth0 -j DROP
on_exit "ip netns exec $ns_w iptables -F"
echo "cut off the workers after $(stat "$db" evaluations) of $total results"
# the master gives up on them and requeues every job they held
wait_until 20 "the master to requeue the cut-off workers' jobs" eval \
  '[ "$(sql "$db" "SELECT count(*) FROM jobs WHERE state = 1")" -eq 0 ] &&
   [ "$(sql "$db" "SELECT count(*) FROM events WHERE id > $last_event AND kind = '"'requeue'"'")" -ge 1 ]'
lost=$(sql "$db" "SELECT count(*) FROM events WHERE id > $last_event AND kind = 'requeue'")
requeued_jobs=$(sql "$db" "SELECT group_concat(job_id) FROM events WHERE id > $last_event AND kind = 'requeue'")
grep -qE "worker .* (silent for|unreachable)" "$TMP/master.log" || fail "the master did not declare the workers gone"
# a worker on the master's side finishes exactly those jobs, then leaves
ip netns exec "$ns_m" "$BIN/ercs-worker" serve --connect "$endpoint" "${keys[@]}" >"$TMP/helper.log" 2>&1 &
helper=$!
PIDS+=("$helper")
wait_until 60 "the requeued jobs ($requeued_jobs) to be finished on the master's side" eval \
  '[ "$(sql "$db" "SELECT count(*) FROM jobs WHERE id IN ($requeued_jobs) AND state != 2")" -eq 0 ]'
kill -TERM "$helper"
wait_exit "$helper" 30
[ "$RC" -eq 0 ] || fail "the helper worker exited with $RC after SIGTERM"
[ $((SECONDS - cut_at)) -lt "$cut_s" ] || fail "the requeue took longer than the ${cut_s} s cut"
during=$(stat "$db" evaluations)
for w in "${workers[@]}"; do kill -0 "$w" || fail "cut-off worker $w died"; done
# the cut lasts cut_s seconds: the fault is a duration, so this one waits
sleep $((cut_s - (SECONDS - cut_at)))
ip netns exec "$ns_w" iptables -F
echo "partition lifted after $((SECONDS - cut_at)) s; $lost lease(s) were lost to it"

# --- they come back --------------------------------------------------------
for w in "${workers[@]}"; do
  name=$(worker_name "$w")
  # a new connection is a new worker: it rejoins as $name#k
  wait_until 90 "worker $name to rejoin" eval "[ \$(grep -cE 'worker $name(#[0-9]+)? joined' '$TMP/master.log') -ge 2 ]"
  echo "worker $name rejoined $((SECONDS - cut_at - cut_s)) s after the partition was lifted"
done
wait_exit "$MASTER" 180
[ "$RC" -eq 0 ] || fail "the master exited with $RC"
for w in "${workers[@]}"; do
  wait_exit "$w" 30
  [ "$RC" -eq 0 ] || fail "worker $w exited with $RC (expected 0 after the master's bye)"
done
[ "$(stat "$db" evaluations)" -gt "$during" ] || fail "the workers delivered nothing after the partition"

finish_against_reference "$db"
dups=$(stat "$db" duplicates)
[ "$dups" -le "$lost" ] || fail "$dups duplicates, more than the $lost leases outstanding at the cut"
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "$(stat "$db" evaluations) evaluations, expected $total"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "a job was quarantined"
echo "ok: cut off for ${cut_s} s, $lost lease(s) requeued and finished elsewhere, $dups duplicate(s), workers back, same export"
