# The one shell library of ERCS's tests: every test script sources it (the
# e2e and faults libraries build on it). It holds what every kind of test
# needs: failing and skipping with a message, the prerequisites (root, the
# tools deploy/install-deps.sh installs) and free TCP ports.
#
# Exit statuses: 0 passed, 77 skipped (ctest SKIP_RETURN_CODE 77), anything
# else failed. No test installs packages: a missing tool fails the test with
# a message naming deploy/install-deps.sh.
set -euo pipefail

fail() { echo "FAIL: $*" >&2; exit 1; }
# skip REASON: ends the test as skipped (exit 77).
skip() { echo "SKIP: $*"; exit 77; }

# need_root WHAT: skips the test unless it runs as root (WHAT needs root).
need_root() {
  [ "$(id -u)" -eq 0 ] || skip "this test needs root ($1); run it as root to include it"
}

# need_tool COMMAND [PACKAGE]: fails unless COMMAND is on PATH.
need_tool() {
  command -v "$1" >/dev/null ||
    fail "$1 is missing (Debian package ${2:-$1}); run deploy/install-deps.sh, which installs every test's tools"
}

# A TCP port that nothing on this machine uses, for a test's master to bind.
# Drawn at random below the kernel's ephemeral range, so that no outgoing
# connection (a worker's, another test's) can be handed it meanwhile, and
# checked with ss against sockets in any state; the ports already handed out
# in this test are remembered (in $TMP, the test's temporary folder, when it
# has one), so that two calls before either binds differ.
# Fast (no interpreter starts: on a loaded machine python3 can take seconds).
# As with any free-port scheme, a port is only free until someone binds it.
free_port() {
  need_tool ss iproute2
  local low high port
  read -r low _ </proc/sys/net/ipv4/ip_local_port_range
  high=$((low - 1))
  low=$((high > 12000 ? high - 10000 : 1024))
  local taken=/dev/null
  [ -d "${TMP:-}" ] && taken=$TMP/.ports
  for _ in $(seq 1 200); do
    port=$((low + RANDOM % (high - low + 1)))
    grep -qx "$port" "$taken" 2>/dev/null && continue
    ss -Htan "sport = :$port" | grep -q . && continue
    echo "$port" >>"$taken"
    echo "$port"
    return
  done
  fail "no free TCP port found in $low-$high"
}
