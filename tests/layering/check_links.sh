#!/usr/bin/env bash
# The worker binary never links SQLite (it never opens a ledger; replay
# reads job files): ldd must list the libraries it does link (ZeroMQ, a
# positive control that ldd worked) and no libsqlite3.
#   check_links.sh ERCS_WORKER
set -euo pipefail
worker=$1
libs=$(ldd "$worker")
if ! grep -q 'libzmq' <<<"$libs"; then
  echo "check_links: ldd $worker lists no libzmq; cannot tell what it links:" >&2
  echo "$libs" >&2
  exit 1
fi
if grep -q 'libsqlite3' <<<"$libs"; then
  echo "check_links: $worker links SQLite:" >&2
  grep 'libsqlite3' <<<"$libs" >&2
  exit 1
fi
echo "check_links: $worker links no SQLite"
