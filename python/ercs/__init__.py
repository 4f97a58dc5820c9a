"""ERCS from Python: a results ledger as pandas DataFrames, and one evaluation.

    import ercs
    ledger = ercs.open("demo.db")          # read-only; safe while a sweep runs
    ledger.sweeps()                        # one row per sweep in the file
    ledger.best("demo")                    # each experiment's best individual
    ledger.generations("demo")             # best / mean per generation
    ledger.individuals("demo")             # every individual, with its genes
    ledger.robustness("demo")              # per-scenario and panel results
    ledger.bodies("search")                # a body search's lineage
    ercs.evaluate("snake-1", "level", [0.5] * 4)   # ercs-worker eval
    ercs.replay("demo.db", 0, "out/champ")   # the champion again, bit for bit, and its gait viewer

Every table method takes an optional sweep name (None: every sweep in the
file) and returns a DataFrame whose columns are the ledger's views
(docs/database.md); genes come back as lists of floats. Opening never
writes: the file is opened with SQLite's read-only URI (mode=ro), so a
copy on another host, or the database of a running master, is read as it
is.
"""
from __future__ import annotations

import json
import os
import shutil
import sqlite3
import subprocess
from pathlib import Path
from typing import Iterable, Optional, Sequence

import pandas as pd

__all__ = ["Ledger", "open", "evaluate", "replay", "find_binary", "EvaluationError"]
__version__ = "0.1.0"

TASKS = ("level", "rotation", "slippery", "weighted", "unlevel", "rough")


class EvaluationError(RuntimeError):
    """ercs-worker eval refused or failed; the message is its own."""


def _genes(text: Optional[str]) -> list:
    if text is None or text == "":
        return []
    # the ledger's genes_text: ';'-separated, 17 significant digits (exact)
    return [float(g) for g in text.replace(";", ",").split(",")]


class Ledger:
    """A results ledger opened read-only. Use ercs.open(path)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: no such ledger")
        uri = "file:" + str(self.path.resolve()) + "?mode=ro"
        self._db = sqlite3.connect(uri, uri=True, timeout=5.0)
        try:
            version = self._db.execute("PRAGMA user_version").fetchone()[0]
            names = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master")}
        except sqlite3.DatabaseError as e:
            self._db.close()
            raise ValueError(f"{self.path}: not an ERCS ledger ({e})") from None
        if "sweeps" not in names or "v_individuals" not in names:
            self._db.close()
            raise ValueError(f"{self.path}: not an ERCS ledger (no sweeps table or v_individuals view)")
        self.schema_version = version
        self._names = names

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "Ledger":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"ercs.Ledger({str(self.path)!r}, schema {self.schema_version})"

    def _frame(self, sql: str, params: Sequence = ()) -> pd.DataFrame:
        return pd.read_sql_query(sql, self._db, params=list(params))

    def _where_sweep(self, sweep: Optional[str], column: str = "sweep") -> tuple[str, list]:
        if sweep is None:
            return "", []
        if sweep not in set(self.sweeps()["name"]):
            raise KeyError(f"{self.path}: no sweep named {sweep!r} (it has: {', '.join(self.sweeps()['name'])})")
        return f" WHERE {column} = ?", [sweep]

    def sweeps(self) -> pd.DataFrame:
        """One row per sweep: name, seed, finished, created_at, versions."""
        return self._frame(
            "SELECT id, name, seed, finished, created_at, ercs_version, git_revision, bullet_version, config_hash "
            "FROM sweeps ORDER BY id")

    def config_text(self, sweep: str) -> str:
        """The sweep file as the master stored it, verbatim."""
        row = self._db.execute("SELECT config_text FROM sweeps WHERE name = ?", (sweep,)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: no sweep named {sweep!r}")
        return row[0]

    def individuals(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """Every individual: experiment, morphology, task, replicate, generation, index, genes (list), fitness,
        valid (NaN: not evaluated yet), origin and parents."""
        where, params = self._where_sweep(sweep)
        df = self._frame("SELECT * FROM v_individuals" + where + " ORDER BY sweep_id, experiment, generation, \"index\"",
                         params)
        df["genes"] = df["genes"].map(_genes)
        return df

    def generations(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """Per experiment and generation: individuals, evaluated, valid, best, mean, complete."""
        where, params = self._where_sweep(sweep)
        return self._frame("SELECT * FROM v_generation_stats" + where + " ORDER BY sweep_id, experiment, generation",
                           params)

    def best(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """Each experiment's best individual (highest fitness, ties to the earliest)."""
        where, params = self._where_sweep(sweep)
        df = self._frame("SELECT * FROM v_best" + where + " ORDER BY sweep_id, experiment", params)
        df["genes"] = df["genes"].map(_genes)
        return df

    def robustness(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """Per-scenario results of robust training and the held-out panels' results, one frame with a `kind`
        column ("scenario" or "panel"); empty when the sweep has neither."""
        where, params = self._where_sweep(sweep)
        parts = []
        if "v_scenario_results" in self._names:
            s = self._frame("SELECT * FROM v_scenario_results" + where, params)
            s.insert(0, "kind", "scenario")
            parts.append(s)
        if "v_panel_results" in self._names:
            p = self._frame("SELECT * FROM v_panel_results" + where, params)
            p.insert(0, "kind", "panel")
            parts.append(p)
        parts = [p for p in parts if not p.empty]
        if not parts:
            return pd.DataFrame(columns=["kind", "sweep", "experiment", "morphology", "task", "scenario", "fitness",
                                         "valid"])
        return pd.concat(parts, ignore_index=True)

    def bodies(self, search: Optional[str] = None) -> pd.DataFrame:
        """A body search's lineage: one row per body of each outer generation (generation, index, body, text,
        parents, operators, fitness); empty for a ledger without body searches."""
        if "bodies" not in self._names:
            return pd.DataFrame(columns=["search", "generation", "idx", "body", "text", "parent_a", "parent_b",
                                         "operators", "fitness"])
        where, params = ("", []) if search is None else (" WHERE b.search = ?", [search])
        return self._frame(
            "SELECT b.search, s.name AS sweep, b.generation, b.idx, b.body, b.text, b.parent_a, b.parent_b, "
            "b.operators, b.fitness FROM bodies b JOIN sweeps s ON s.id = b.sweep_id" + where +
            " ORDER BY b.search, b.generation, b.idx", params)

    def workers(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """The worker connections the master recorded (schema 8): state, jobs held, accepted results, times;
        empty for a ledger written before them."""
        if "workers" not in self._names:
            return pd.DataFrame(columns=["sweep", "worker", "own", "state", "threads", "leases", "results",
                                         "joined_at", "seen_at", "left_at"])
        where, params = ("", []) if sweep is None else (" WHERE s.name = ?", [sweep])
        return self._frame(
            "SELECT s.name AS sweep, w.worker, w.own, w.state, w.threads, w.leases, w.results, w.joined_at, "
            "w.seen_at, w.left_at FROM workers w JOIN sweeps s ON s.id = w.sweep_id" + where +
            " ORDER BY s.name, w.joined_at, w.worker", params)

    def verifications(self, sweep: Optional[str] = None) -> pd.DataFrame:
        """Every concluded verification: job, purpose, outcome, who ran it."""
        if sweep is None:
            return self._frame("SELECT v.*, s.name AS sweep FROM verifications v JOIN sweeps s ON s.id = v.sweep_id")
        return self._frame("SELECT v.*, s.name AS sweep FROM verifications v JOIN sweeps s ON s.id = v.sweep_id "
                           "WHERE s.name = ?", [sweep])


def open(path: str | os.PathLike) -> Ledger:  # noqa: A001 (the package's entry point, like sqlite3.connect)
    """Opens a results ledger read-only."""
    return Ledger(path)


def find_binary(name: str) -> str:
    """Where an ERCS binary is: $ERCS_BIN_DIR, then the checkout's build/bin, then PATH."""
    candidates = []
    if os.environ.get("ERCS_BIN_DIR"):
        candidates.append(Path(os.environ["ERCS_BIN_DIR"]) / name)
    candidates.append(Path(__file__).resolve().parents[2] / "build" / "bin" / name)
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return str(c)
    found = shutil.which(name)
    if found:
        return found
    raise FileNotFoundError(f"{name} not found in $ERCS_BIN_DIR, {candidates[-1].parent} or PATH: build ERCS first "
                            "(deploy/build.sh) or set ERCS_BIN_DIR")


def evaluate(morphology: str, task: str | int, genes: Iterable[float], *, duration: Optional[float] = None,
             sweep: Optional[str | os.PathLike] = None, drive: Optional[str] = None,
             drive_ratio: Optional[float] = None, seed: Optional[int] = None, extra: Sequence[str] = ()) -> dict:
    """Evaluates one control strategy with `ercs-worker eval`: the same code, physics and bits as a sweep's
    worker. Returns {"fitness", "valid", "energy", "steps", "wall_s"}; raises EvaluationError with the worker's
    own message for bad input (a wrong gene count, a gene outside [0, 1], an unknown morphology or task)."""
    args = [find_binary("ercs-worker"), "eval", "--morphology", str(morphology), "--task", str(task),
            "--genes", ",".join(repr(float(g)) for g in genes)]
    if duration is not None:
        args += ["--duration", repr(float(duration))]
    if sweep is not None:
        args += ["--sweep", str(sweep)]
    if drive is not None:
        args += ["--drive", drive]
    if drive_ratio is not None:
        args += ["--drive-ratio", repr(float(drive_ratio))]
    if seed is not None:
        args += ["--seed", str(int(seed))]
    args += list(extra)
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        raise EvaluationError((done.stderr or done.stdout).strip() or f"ercs-worker eval exited {done.returncode}")
    lines = [l for l in done.stdout.splitlines() if l.startswith("{")]
    if not lines:
        raise EvaluationError("ercs-worker eval printed no result: " + done.stdout.strip())
    return json.loads(lines[-1])


def replay(db: str | os.PathLike, experiment: int, out: str | os.PathLike, *, sweep: Optional[str] = None,
           generation: Optional[int] = None, index: Optional[int] = None) -> dict:
    """Re-simulates a stored individual (default: the experiment's best) with `ercs-worker replay`, which checks
    the stored fitness bit for bit, and writes OUT.gltf and OUT.html (the gait viewer). Returns {"stored",
    "replayed" (floats), "same_bits" (bool), "html", "gltf" (paths)}; raises EvaluationError with the worker's
    message when it cannot replay (no such experiment, a folder that does not exist, a fitness not reproduced)."""
    args = [find_binary("ercs-worker"), "replay", "--db", str(db), "--experiment", str(int(experiment)),
            "--out", str(out)]
    if sweep is not None:
        args += ["--sweep", sweep]
    if generation is not None:
        args += ["--generation", str(int(generation))]
        if index is not None:
            args += ["--index", str(int(index))]
    done = subprocess.run(args, capture_output=True, text=True)
    values = {}
    for line in done.stdout.splitlines():
        for key, label in (("stored", "stored fitness:"), ("replayed", "replayed fitness:")):
            if line.startswith(label):
                values[key] = float(line[len(label):].strip())
    if done.returncode != 0 or "stored" not in values or "replayed" not in values:
        raise EvaluationError((done.stderr + done.stdout).strip() or f"ercs-worker replay exited {done.returncode}")
    out = str(out)
    return {"stored": values["stored"], "replayed": values["replayed"],
            "same_bits": values["stored"].hex() == values["replayed"].hex() and "bit for bit" in done.stdout,
            "html": out + ".html", "gltf": out + ".gltf"}
