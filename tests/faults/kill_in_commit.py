#!/usr/bin/env python3
"""kill_in_commit.py PID DB TIMEOUT_S [MIN_EVALUATIONS]: SIGKILL process PID
while its main thread is inside a write or sync of the SQLite ledger DB (the
database file or its -wal), i.e. while a transaction is being committed;
with MIN_EVALUATIONS, only once DB holds that many evaluations (so the
watcher can start with the master and still let it make progress first).

Watches /proc/PID/syscall (needs ptrace access to PID: root or the same user
with ptrace allowed) and kills at the first write/pwrite64/fsync/fdatasync
whose file descriptor is the ledger. Prints what it interrupted, e.g.
"fdatasync of x.db-wal". Exit 0: killed; 1: no commit seen within TIMEOUT_S;
2: PID ended first.
"""
import os
import signal
import sqlite3
import sys
import time

# x86_64 and aarch64 numbers of the calls SQLite commits with
CALLS = {
    "x86_64": {1: "write", 18: "pwrite64", 74: "fsync", 75: "fdatasync"},
    "aarch64": {64: "write", 68: "pwrite64", 82: "fsync", 83: "fdatasync"},
}[os.uname().machine]


def main():
    pid, db, timeout = int(sys.argv[1]), os.path.realpath(sys.argv[2]), float(sys.argv[3])
    at_least = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    ledger = {db, db + "-wal"}
    try:
        fd = os.open(f"/proc/{pid}/syscall", os.O_RDONLY)
    except OSError:
        return 2
    end = time.monotonic() + timeout
    while at_least > 0:
        if time.monotonic() > end:
            return 1
        try:
            con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
            have = con.execute("SELECT count(*) FROM evaluations").fetchone()[0]
            con.close()
        except sqlite3.Error:
            have = 0  # not created yet
        if have >= at_least:
            break
        if not os.path.exists(f"/proc/{pid}"):
            return 2
        time.sleep(0.02)
    while time.monotonic() < end:
        try:
            fields = os.pread(fd, 256, 0).split()
        except OSError:
            return 2
        if not fields or not fields[0].isdigit():
            continue  # "running", or an exited task
        call = CALLS.get(int(fields[0]))
        if call is None:
            continue
        try:
            path = os.readlink(f"/proc/{pid}/fd/{int(fields[1], 16)}")
        except OSError:
            continue
        if path in ledger:
            os.kill(pid, signal.SIGKILL)
            print(f"{call} of {os.path.basename(path)}")
            return 0
    return 1


if __name__ == "__main__":
    sys.exit(main())
