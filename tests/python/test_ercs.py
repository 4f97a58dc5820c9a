"""python/ercs against a real ledger (ERCS_TEST_DB, made by python_test.sh
from tests/e2e/tiny.toml: 2 morphologies x 2 tasks, population 8, 3
generations)."""
import hashlib
import os
import sqlite3
import tempfile
import unittest

import ercs

DB = os.environ["ERCS_TEST_DB"]


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


class LedgerTest(unittest.TestCase):
    def setUp(self):
        self.ledger = ercs.open(DB)

    def tearDown(self):
        self.ledger.close()

    def test_best_has_one_row_per_experiment_with_genes_as_floats(self):
        best = self.ledger.best("tiny")
        self.assertEqual(len(best), 4)
        self.assertEqual(sorted(best["morphology"].unique()), ["snake-1", "starfish-0"])
        for genes in best["genes"]:
            self.assertTrue(all(isinstance(g, float) and 0 <= g <= 1 for g in genes))
            self.assertEqual(len(genes) % 4, 0)

    def test_individuals_count_population_times_generations(self):
        ind = self.ledger.individuals("tiny")
        self.assertEqual(len(ind), 4 * 8 * 3)
        self.assertTrue(ind["fitness"].notna().all())

    def test_best_of_each_experiment_is_the_max_over_its_individuals(self):
        ind = self.ledger.individuals("tiny")
        best = self.ledger.best("tiny").set_index("experiment")["best_fitness"]
        for experiment, fitness in ind.groupby("experiment")["fitness"].max().items():
            self.assertEqual(fitness, best[experiment])

    def test_generations_are_complete_and_ordered(self):
        gens = self.ledger.generations("tiny")
        self.assertEqual(len(gens), 4 * 3)
        self.assertTrue((gens["complete"] == 1).all())
        self.assertEqual(list(gens[gens["experiment"] == 0]["generation"]), [0, 1, 2])

    def test_workers_are_the_connections_that_ran_the_sweep_and_all_left(self):
        w = self.ledger.workers()
        self.assertGreaterEqual(len(w), 1)
        self.assertTrue((w["state"] == "left").all())
        self.assertTrue(w["left_at"].notna().all())
        self.assertGreaterEqual(int(w["results"].sum()), 1)

    def test_a_sweep_without_robustness_or_bodies_gives_empty_frames(self):
        self.assertTrue(self.ledger.robustness("tiny").empty)
        self.assertTrue(self.ledger.bodies().empty)

    def test_an_unknown_sweep_is_a_key_error_naming_what_the_file_has(self):
        with self.assertRaises(KeyError) as e:
            self.ledger.best("nope")
        self.assertIn("tiny", str(e.exception))

    def test_config_text_is_the_sweep_file(self):
        self.assertIn('name = "tiny"', self.ledger.config_text("tiny"))


class OpenTest(unittest.TestCase):
    def test_opening_and_querying_never_writes(self):
        before = digest(DB)
        with ercs.open(DB) as ledger:
            ledger.individuals()
            ledger.best()
            with self.assertRaises(sqlite3.OperationalError):
                ledger._db.execute("DELETE FROM sweeps")
        self.assertEqual(digest(DB), before)

    def test_a_missing_file_is_file_not_found_naming_it(self):
        with self.assertRaises(FileNotFoundError) as e:
            ercs.open("/nonexistent/x.db")
        self.assertIn("/nonexistent/x.db", str(e.exception))

    def test_a_file_that_is_not_a_ledger_is_a_value_error_naming_it(self):
        with tempfile.NamedTemporaryFile(suffix=".db") as f:
            f.write(b"not a database at all" * 100)
            f.flush()
            with self.assertRaises(ValueError) as e:
                ercs.open(f.name)
            self.assertIn(f.name, str(e.exception))
        with tempfile.TemporaryDirectory() as d:
            other = os.path.join(d, "other.db")
            sqlite3.connect(other).execute("CREATE TABLE t (x)").connection.close()
            with self.assertRaises(ValueError) as e:
                ercs.open(other)
            self.assertIn("not an ERCS ledger", str(e.exception))


class EvaluateTest(unittest.TestCase):
    def test_evaluate_returns_the_workers_result(self):
        r = ercs.evaluate("snake-1", "level", [0.5] * 4, duration=1)
        self.assertEqual(set(r), {"fitness", "valid", "energy", "steps", "wall_s"})
        self.assertTrue(r["valid"])
        self.assertEqual(r["steps"], 240)
        again = ercs.evaluate("snake-1", 0, [0.5] * 4, duration=1)
        self.assertEqual(r["fitness"].hex(), again["fitness"].hex())

    def test_bad_genes_raise_the_workers_own_message(self):
        with self.assertRaises(ercs.EvaluationError) as e:
            ercs.evaluate("snake-1", "level", [1.5] * 4, duration=1)
        self.assertIn("outside [0, 1]", str(e.exception))
        with self.assertRaises(ercs.EvaluationError) as e:
            ercs.evaluate("no-such-body", "level", [0.5] * 4, duration=1)
        self.assertIn("no-such-body", str(e.exception))


class ReplayTest(unittest.TestCase):
    def test_a_champion_replays_bit_for_bit_and_writes_its_viewer(self):
        with tempfile.TemporaryDirectory() as d:
            r = ercs.replay(DB, 1, os.path.join(d, "champ"))
            self.assertTrue(r["same_bits"])
            self.assertEqual(r["stored"].hex(), r["replayed"].hex())
            with ercs.open(DB) as ledger:
                best = ledger.best("tiny").set_index("experiment")["best_fitness"]
            self.assertEqual(r["stored"], best[1])
            self.assertTrue(os.path.getsize(r["html"]) > 1000)

    def test_an_unknown_experiment_raises_the_workers_message(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(ercs.EvaluationError) as e:
                ercs.replay(DB, 99, os.path.join(d, "x"))
            self.assertIn("99", str(e.exception))


if __name__ == "__main__":
    unittest.main()
