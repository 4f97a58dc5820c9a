#!/usr/bin/env python3
"""Runs one sweep with `ercs-master run --local-workers N` and measures it.

    sweep_probe.py run --sweep S.toml --db D.db --workers N [--capacity C]
                       [--bin DIR] [--out RESULT.json] [--interval 0.1] [-- MASTER ARGS...]
    sweep_probe.py show RESULT.json...

`run` starts the master (a fresh database: an existing one is refused),
samples /proc every --interval seconds until it exits, then reads the ledger
(read-only) and prints one JSON object (also written to --out):

  wall_s            master process lifetime, spawn to exit: the sweep's cost,
                    including worker spawn and connect, the last generation's
                    tail and shutdown
  evaluations       results stored; individuals = chromosomes bred;
                    results_reused = individuals served by the elite cache
  evals_per_s       evaluations / wall_s
  eval_wall_s       sum of the evaluations' wall_s (Evaluate() time in workers)
  idle_share        1 - eval_wall_s / (workers * wall_s): the share of the
                    workers' time (counted over the master's whole lifetime)
                    not spent in Evaluate(); meaningful with capacity 1 and
                    no more workers than cores
  cpu_idle_share    1 - workers_cpu_s / (min(workers * capacity, cores) * wall_s):
                    the same from the workers' CPU time, valid for any capacity
  total_cpu_s       CPU time of the master and its workers (wait4); cpu_s_per_eval
                    = total_cpu_s / evaluations: the load-independent cost
  steady_idle_share the idle share between the first and the last commit
                    (results after the first one): what is left once the
                    fixed start-up and shutdown are taken out
  starved_share     time the workers' evaluation threads waited for a job
                    between two jobs (their queue was empty), over
                    workers * capacity * wall_s: starvation proper, apart from
                    the per-job costs and the CPU contention that idle_share
                    also counts; thread_times has the threads' whole account
                    (ran jobs, sent results, waited between jobs and before
                    the first), from each worker's "stopped:" log line
  startup_s         master spawn to the first committed result (spawn,
                    connect, first evaluation); tail_s: last commit to exit
  master_peak_rss_mb, worker_peak_rss_mb  VmHWM of the master and the largest
                    of its worker children (sampled; VmHWM is a high-water mark,
                    so a sample taken late still sees an earlier peak)
  db_bytes, db_bytes_per_1000_evals  the ledger (+ -wal if left) after exit
  loadavg_start, loadavg_end  /proc/loadavg 1-minute figure

Evaluations are attributed to workers as a whole, not one by one: the
ledger's evaluations.worker holds the result's host name, the same for all
local workers. Workers are the master's children whose command line has
"serve". Linux only (/proc).
"""
import argparse
import json
import os
import re
import sqlite3
import subprocess
import sys
import time

TICKS = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def status_kb(pid, key):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def cpu_s(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICKS  # utime, stime
    except (OSError, IndexError):
        return None


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(p) for p in f.read().split()]
    except OSError:
        return []


def is_worker(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return b"serve" in f.read().split(b"\0")
    except OSError:
        return False


def iso_to_epoch(text):
    # committed_at: "YYYY-MM-DDTHH:MM:SS.mmmZ" (UTC)
    import calendar
    base, ms = text.rstrip("Z").split(".")
    return calendar.timegm(time.strptime(base, "%Y-%m-%dT%H:%M:%S")) + int(ms) / 1000.0


def ledger_facts(db):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        row = con.execute("SELECT id, name FROM sweeps ORDER BY id DESC LIMIT 1").fetchone()
        if row is None:
            sys.exit(f"sweep_probe: {db} holds no sweep")
        sweep_id, name = row
        n, wall, first, last = con.execute(
            "SELECT count(*), coalesce(sum(e.wall_s), 0), min(e.committed_at), max(e.committed_at) "
            "FROM evaluations e JOIN jobs j ON j.id = e.job_id WHERE j.sweep_id = ?", (sweep_id,)).fetchone()
        # Evaluate() time of the results after the first one: their work lies
        # (nearly) within first..last commit, the steady part of the sweep
        steady_wall = con.execute(
            "SELECT coalesce(sum(e.wall_s), 0) FROM evaluations e JOIN jobs j ON j.id = e.job_id "
            "WHERE j.sweep_id = ? AND e.committed_at > ?", (sweep_id, first)).fetchone()[0] if first else 0
        individuals, distinct = con.execute(
            "SELECT count(*), count(DISTINCT job_id) FROM individuals WHERE sweep_id = ?", (sweep_id,)).fetchone()
        experiments = con.execute("SELECT count(*) FROM experiments WHERE sweep_id = ?", (sweep_id,)).fetchone()[0]
        finished = con.execute("SELECT finished FROM sweeps WHERE id = ?", (sweep_id,)).fetchone()[0]
        events = dict(con.execute("SELECT kind, count(*) FROM events WHERE sweep_id = ? GROUP BY kind",
                                  (sweep_id,)).fetchall())
    finally:
        con.close()
    return {
        "sweep": name, "finished": bool(finished), "experiments": experiments,
        "evaluations": n, "individuals": individuals, "results_reused": individuals - distinct,
        "eval_wall_s": wall, "steady_eval_wall_s": steady_wall, "first_commit": iso_to_epoch(first) if first else None,
        "last_commit": iso_to_epoch(last) if last else None, "events": events,
    }


STOPPED = re.compile(r"stopped: (\d+) job\(s\); evaluation threads ran jobs ([\d.]+) s, sent results ([\d.]+) s, "
                     r"waited ([\d.]+) s for a job between jobs and ([\d.]+) s before the first")


def thread_times(log_path):
    """Sums the evaluation threads' account over the workers' "stopped:" lines."""
    t = {"workers": 0, "jobs": 0, "ran_s": 0.0, "sent_s": 0.0, "between_s": 0.0, "before_first_s": 0.0}
    with open(log_path, errors="replace") as f:
        for line in f:
            m = STOPPED.search(line)
            if not m:
                continue
            t["workers"] += 1
            t["jobs"] += int(m.group(1))
            for key, g in (("ran_s", 2), ("sent_s", 3), ("between_s", 4), ("before_first_s", 5)):
                t[key] += float(m.group(g))
    t["sent_us_per_job"] = 1e6 * t["sent_s"] / t["jobs"] if t["jobs"] else None
    return t


def run(args):
    if os.path.exists(args.db):
        sys.exit(f"sweep_probe: {args.db} exists; each measured run needs a fresh database")
    master = os.path.join(args.bin, "ercs-master")
    cmd = [master, "run", "--sweep", args.sweep, "--db", args.db, "--local-workers", str(args.workers),
           "--worker-capacity", str(args.capacity), "--worker-prefetch", str(args.prefetch),
           "--bind", args.bind] + args.master_args
    log_path = args.log or args.db + ".log"  # worker "stopped:" lines are read back from it
    log = open(log_path, "w")
    load_start = loadavg()
    t0_epoch = time.time()
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    master_hwm = 0
    master_cpu = 0.0
    workers = {}  # pid -> {first, last, hwm, cpu}
    rusage = None
    while True:
        pid, wait_status, ru = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            rusage = ru
            break
        now = time.monotonic() - t0
        master_hwm = max(master_hwm, status_kb(proc.pid, "VmHWM") or 0)
        master_cpu = max(master_cpu, cpu_s(proc.pid) or 0.0)
        for c in children(proc.pid):
            w = workers.get(c)
            if w is None:
                if not is_worker(c):
                    continue
                w = workers[c] = {"first": now, "last": now, "hwm": 0, "cpu": 0.0}
            w["last"] = now
            w["hwm"] = max(w["hwm"], status_kb(c, "VmHWM") or 0)
            w["cpu"] = max(w["cpu"], cpu_s(c) or 0.0)
        time.sleep(args.interval)
    wall = time.monotonic() - t0
    t_end_epoch = t0_epoch + wall
    proc.returncode = os.waitstatus_to_exitcode(wait_status)
    load_end = loadavg()
    total_cpu = rusage.ru_utime + rusage.ru_stime  # the master and its reaped workers
    if proc.returncode != 0 and not os.path.exists(args.db):
        sys.exit(f"sweep_probe: ercs-master exited with status {proc.returncode} before creating {args.db}"
                 f" (log: {log_path})")
    log.close()
    facts = ledger_facts(args.db)
    times = thread_times(log_path)
    db_bytes = sum(os.path.getsize(p) for p in (args.db, args.db + "-wal") if os.path.exists(p))
    ncores = os.cpu_count() or 1
    slots = min(args.workers * args.capacity, ncores)
    workers_cpu = max(0.0, total_cpu - master_cpu)
    n = facts["evaluations"]
    out = {
        "sweep_file": args.sweep, "db": args.db, "workers": args.workers, "capacity": args.capacity,
        "prefetch": args.prefetch,
        "exit_status": proc.returncode, "sweep": facts["sweep"], "finished": facts["finished"],
        "experiments": facts["experiments"], "wall_s": wall,
        "evaluations": n, "individuals": facts["individuals"], "results_reused": facts["results_reused"],
        "evals_per_s": n / wall if wall > 0 else 0,
        "eval_wall_s": facts["eval_wall_s"],
        "mean_eval_s": facts["eval_wall_s"] / n if n else 0,
        "idle_share": 1 - facts["eval_wall_s"] / (args.workers * wall) if args.workers else None,
        "cpu_idle_share": 1 - workers_cpu / (slots * wall) if slots else None,
        "steady_idle_share": (1 - facts["steady_eval_wall_s"] /
                              (args.workers * (facts["last_commit"] - facts["first_commit"])))
        if args.workers and facts["first_commit"] and facts["last_commit"] > facts["first_commit"] else None,
        "starved_share": times["between_s"] / (args.workers * args.capacity * wall)
        if times["workers"] and args.workers else None,
        "thread_times": times,
        "startup_s": facts["first_commit"] - t0_epoch if facts["first_commit"] else None,
        "tail_s": t_end_epoch - facts["last_commit"] if facts["last_commit"] else None,
        "master_cpu_s": master_cpu, "workers_cpu_s": workers_cpu, "total_cpu_s": total_cpu,
        "cpu_s_per_eval": total_cpu / n if n else None,
        "master_peak_rss_mb": master_hwm / 1024,
        "worker_peak_rss_mb": max((w["hwm"] for w in workers.values()), default=0) / 1024,
        "worker_processes_seen": len(workers),
        "db_bytes": db_bytes, "db_bytes_per_1000_evals": db_bytes * 1000 / n if n else None,
        "events": facts["events"], "loadavg_start": load_start, "loadavg_end": load_end,
    }
    text = json.dumps(out, indent=1)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    print(text)
    if proc.returncode != 0:
        sys.exit(f"sweep_probe: ercs-master exited with status {proc.returncode} (log: {log_path})")


def show(args):
    cols = ["workers", "capacity", "wall_s", "evaluations", "evals_per_s", "idle_share", "cpu_idle_share",
            "startup_s", "master_peak_rss_mb", "worker_peak_rss_mb", "loadavg_start"]
    print(" ".join(f"{c:>12}" for c in cols))
    for path in args.files:
        with open(path) as f:
            r = json.load(f)
        cells = []
        for c in cols:
            v = r.get(c)
            cells.append(f"{v:>12.4g}" if isinstance(v, float) else f"{v!s:>12}")
        print(" ".join(cells))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--sweep", required=True)
    r.add_argument("--db", required=True)
    r.add_argument("--workers", type=int, required=True)
    r.add_argument("--capacity", type=int, default=1)
    r.add_argument("--prefetch", type=int, default=1)  # the master's default
    r.add_argument("--bin", default=os.environ.get("ERCS_BIN_DIR", "build/bin"))
    r.add_argument("--bind", default="tcp://127.0.0.1:*")
    r.add_argument("--out")
    r.add_argument("--log")
    r.add_argument("--interval", type=float, default=0.1)
    r.add_argument("master_args", nargs="*")
    s = sub.add_parser("show")
    s.add_argument("files", nargs="+")
    args = p.parse_args()
    run(args) if args.cmd == "run" else show(args)


if __name__ == "__main__":
    main()
