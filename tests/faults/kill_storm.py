#!/usr/bin/env python3
"""kill_storm.py MASTER_PID DB KILLS SEED: kill -9 random local workers of the
master MASTER_PID (its `ercs-worker serve` children) at random moments until
KILLS kills are done or the master ends. Prints one line per kill; exit 0
when all KILLS happened, 1 if the master ended first.

Never lets a job reach three deaths (that would rightly quarantine it): a
worker is killed only if none of its leases in ledger DB has two deaths and
no pending job has two (one could be leased to it at any moment), and the
next kill waits until the master has released the victim's leases, so their
deaths are in the ledger before the next decision. Leases are committed
before their job is sent, so the ledger shows every job a worker may hold.
"""
import os
import random
import signal
import socket
import sqlite3
import sys
import time


def children(pid):
    """Pids of pid's `ercs-worker serve` children (the launcher forks them)."""
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            pids = [int(p) for p in f.read().split()]
    except OSError:
        return []
    out = []
    for p in pids:
        try:
            with open(f"/proc/{p}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if b"serve" in argv:
            out.append(p)
    return out


def main():
    master, db, want, seed = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    rng = random.Random(seed)
    host = socket.gethostname()
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)

    def count(query, *args):
        return con.execute(query, args).fetchone()[0]

    def master_alive():
        try:
            with open(f"/proc/{master}/stat") as f:
                return f.read().split(") ")[1][0] != "Z"
        except OSError:
            return False

    kills = 0
    started = time.monotonic()
    while kills < want and master_alive():
        time.sleep(rng.uniform(0, 0.3))
        live = children(master)
        if not live:
            continue
        # a pending job with two deaths could reach the victim at any moment
        if count("SELECT count(*) FROM jobs WHERE state = 0 AND deaths >= 2"):
            continue
        victim = rng.choice(live)
        name = f"{host}:{victim}"
        held = con.execute("SELECT id, deaths FROM jobs WHERE state = 1 AND lease_worker = ?", (name,)).fetchall()
        if any(deaths >= 2 for _, deaths in held):
            continue
        try:
            os.kill(victim, signal.SIGKILL)
        except ProcessLookupError:
            continue
        kills += 1
        what = ("holding " + ", ".join(f"job {j} (deaths {d} before)" for j, d in held)) if held else "idle"
        print(f"{time.monotonic() - started:6.2f} s  kill {kills}: worker {name} {what}", flush=True)
        # the master releases its leases (death strikes) before the next kill
        deadline = time.monotonic() + 60
        while count("SELECT count(*) FROM jobs WHERE state = 1 AND lease_worker = ?", name):
            if time.monotonic() > deadline or not master_alive():
                print(f"the lease of killed worker {name} was not released", flush=True)
                return 1
            time.sleep(0.02)
    return 0 if kills >= want else 1


if __name__ == "__main__":
    sys.exit(main())
