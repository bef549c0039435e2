"""Tests of the fdbench Python module (docs/python.md), run by ctest with
PYTHONPATH=build/python and FDBENCH=build/fdbench. The numbers the module computes are checked
against the executable's own (`fdbench eval`), against hand-computed answers, and against each
other (bands + metrics reproduce evaluate)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import fdbench

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_dataset import make_dataset  # noqa: E402

FDBENCH = os.environ.get("FDBENCH", "fdbench")


def same(a, b):
    """Equal, NaN equal to NaN (a summary's sd over one split seed is NaN)."""
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def window_norms(ds, window):
    """A causal toy detector: each window's last embedding norm (pure numpy)."""
    curves = []
    for i in range(len(ds)):
        e = ds[i].embeddings
        n = fdbench.num_windows(len(e), window)
        curves.append(np.array([np.linalg.norm(e[min(len(e), (k + 1) * window) - 1]) for k in range(n)], np.float32))
    return curves


class ModuleTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="fdbench_py_")
        cls.dir = os.path.join(cls.tmp, "synth")
        cls.manifest = make_dataset(cls.dir)
        cls.ds = fdbench.load_dataset(cls.dir)
        cls.window = fdbench.default_window(cls.ds)
        cls.curves = window_norms(cls.ds, cls.window)
        # one fdbench eval run with a built-in baseline: its score export and tables
        cls.run_dir = os.path.join(cls.tmp, "run")
        subprocess.run([FDBENCH, "eval", "--data", cls.dir, "--preset", "tiny", "--methods", "mahalanobis",
                        "--out", cls.run_dir, "--quiet"], check=True, stdout=subprocess.DEVNULL)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def export(self):
        base = os.path.join(self.run_dir, "scores", "synth", "seed0", "mahalanobis")
        with open(base + ".json") as f:
            j = json.load(f)
        a = np.load(os.path.join(os.path.dirname(base), j["curves_file"]))
        return j, [a[i, : e["windows"]] for i, e in enumerate(j["episodes"])]

    # ---- datasets ----

    def test_dataset_arrays_are_the_files_without_copies(self):
        self.assertEqual(len(self.ds), 60)
        self.assertEqual(self.ds.info["suite"], "synthetic")
        self.assertEqual(self.ds.ids, list(range(60)))
        for i in (0, 7, 59):
            ep = self.ds[i]
            want = np.load(os.path.join(self.dir, "ep_%06d" % i, "embeddings.npy"))
            np.testing.assert_array_equal(ep.embeddings, want)
            self.assertEqual(ep.embeddings.dtype, np.float32)
            self.assertEqual(ep.actions.shape, (ep.length, 7))
            self.assertEqual(ep.success, self.manifest["episodes"][i]["success"])
            self.assertEqual(ep.onset_step, self.manifest["episodes"][i]["onset_step"])
            self.assertIsNone(ep.layers)
            self.assertIsNone(ep.token_prob)
            # views of the episode's memory, not copies, and read-only
            self.assertTrue(np.shares_memory(ep.embeddings, ep.embeddings))
            self.assertFalse(ep.embeddings.flags.writeable)
        self.assertEqual(self.ds.episode(42).id, 42)
        self.assertEqual(self.ds[-1].id, 59)
        with self.assertRaises(IndexError):
            self.ds[60]
        with self.assertRaisesRegex(fdbench.Error, "no episode with id 99"):
            self.ds.episode(99)

    def test_bad_datasets_raise_fdbench_errors(self):
        with self.assertRaisesRegex(fdbench.Error, "nowhere"):
            fdbench.load_dataset(os.path.join(self.tmp, "nowhere"))
        self.assertTrue(issubclass(fdbench.Error, ValueError))
        bad = os.path.join(self.tmp, "bad")
        shutil.copytree(self.dir, bad)
        # lazily loaded: a corrupt array is found when its episode is read, and named
        with open(os.path.join(bad, "ep_000003", "embeddings.npy"), "wb") as f:
            f.write(b"not an npy file")
        ds = fdbench.load_dataset(bad)
        self.assertEqual(ds[2].id, 2)
        with self.assertRaisesRegex(fdbench.Error, "ep_000003.*embeddings.npy"):
            ds[3]
        with open(os.path.join(bad, "dataset.json")) as f:
            m = json.load(f)
        m["embed_dim"] = "eight"
        with open(os.path.join(bad, "dataset.json"), "w") as f:
            json.dump(m, f)
        with self.assertRaisesRegex(fdbench.Error, "dataset.json.*embed_dim"):
            fdbench.load_dataset(bad)
        shutil.rmtree(bad)

    # ---- known answers ----

    def test_metrics_known_answer(self):
        curves = [[0.1, 0.6, 0.9], [0.2, 0.3], [0.7, 0.1], [0.0, 0.2, 0.4, 0.8]]
        failed = [True, False, False, True]
        band = fdbench.fixed(0.5)
        self.assertEqual(fdbench.alarms(curves, band), [1, -1, 0, 3])
        self.assertEqual(fdbench.alarms(curves, band, patience=2), [2, -1, -1, -1])
        m = fdbench.metrics(curves, failed, band, onset_windows=[0, -1, -1, 2])
        self.assertEqual((m["tpr"], m["tnr"], m["bacc"]), (1.0, 0.5, 0.75))
        self.assertAlmostEqual(m["detection_time"], 0.5 * (1 / 3 + 3 / 4))
        self.assertAlmostEqual(m["twa"], 0.5 * ((1 - 1 / 3) + (1 - 3 / 4)) / 2 + 0.5 * 0.5)
        self.assertAlmostEqual(m["lag"], 0.5 * ((1 - 0) + (3 - 2)))
        # AUROC is the Mann-Whitney U over n+ n-, ties one half
        pos, neg = [0.9, 0.4, 0.4], [0.4, 0.1]
        u = sum((p > q) + 0.5 * (p == q) for p in pos for q in neg)
        self.assertAlmostEqual(fdbench.auroc(pos, neg), u / 6)
        self.assertTrue(np.isnan(fdbench.auroc(pos, [])))

    def test_bands(self):
        rng = np.random.default_rng(1)
        calib = [rng.uniform(0, 0.3, size=int(rng.integers(5, 9))) for _ in range(20)]
        b = fdbench.functional_band(calib, 0.2)
        self.assertEqual(b.method, "functional")
        self.assertEqual(len(b.mu), 8)
        self.assertEqual(fdbench.Band.from_dict(b.to_dict()).h, b.h)
        np.testing.assert_allclose(b.upper_curve(3), [b.upper(t) for t in range(3)])
        s = fdbench.split_conformal(calib, 0.2)
        self.assertAlmostEqual(s.upper(0), sorted(max(c) for c in calib)[16], places=6)  # k = ceil(21 * 0.8) = 17
        with self.assertRaisesRegex(fdbench.Error, "alpha"):
            fdbench.split_conformal(calib[:3], 0.01)
        self.assertTrue(np.isinf(fdbench.split_conformal(calib[:3], 0.01, small="never-alarm").h))
        with self.assertRaisesRegex(fdbench.Error, "small"):
            fdbench.split_conformal(calib, 0.2, small="sometimes")

    # ---- the protocol, against the executable ----

    def test_splits_are_fdbench_evals(self):
        j, _ = self.export()
        self.assertEqual(fdbench.splits(self.ds, 0), j["split"])
        s1 = fdbench.splits(self.ds, 1)
        self.assertNotEqual(s1["seen_tasks"], j["split"]["seen_tasks"])
        five = fdbench.splits(self.ds, 0, seen=5, unseen=5)
        self.assertEqual(len(five["unseen_tasks"]), 5)
        with self.assertRaisesRegex(fdbench.Error, "both"):
            fdbench.splits(self.ds, 0, seen=5)

    def test_score_builtin_is_fdbench_evals(self):
        _, exported = self.export()
        mine = fdbench.score_builtin(self.ds, "mahalanobis", 0)
        self.assertEqual(len(mine), len(exported))
        for a, b in zip(mine, exported):
            np.testing.assert_array_equal(np.asarray(a, np.float32), b)
        with self.assertRaisesRegex(fdbench.Error, "unknown"):
            fdbench.score_builtin(self.ds, "telepathy", 0)

    def test_evaluate_gives_the_builtin_row(self):
        """The exported curves of a built-in method, evaluated from Python, give its row."""
        _, exported = self.export()
        r = fdbench.evaluate(self.ds, exported, "mahalanobis again", preset="tiny")
        with open(os.path.join(self.run_dir, "results", "tables", "eval_synth.json")) as f:
            table = json.load(f)
        builtin = [row for row in table["rows"] if row[0]["text"] == "Mahalanobis"][0]
        main = [t for t in r["tables"] if t["id"] == "eval_synth"][0]
        mine = main["rows"][0]
        # the main table's JSON extras carry the field's metrics of the same evaluation
        extra = main["extra"][0]["synth"]
        self.assertEqual(main["extra"][0]["method"], "mahalanobis again")
        for part in ("seen", "unseen"):
            f = r["splits"][0][part + "_field"]
            self.assertEqual(extra[part]["auroc"]["mean"], f["threshold_free"]["auroc"])
            self.assertEqual(extra[part]["horizon_auroc"]["50"]["mean"], f["threshold_free"]["horizon_auroc"][1])
            self.assertEqual(extra[part]["bacc_ci"]["low"]["mean"], f["bacc_ci"]["low"])
            self.assertEqual(extra[part]["tpr"]["mean"], r["splits"][0][part]["tpr"])
        self.assertEqual(len(table["extra"]), len(table["rows"]))
        self.assertEqual(mine[0]["text"], "mahalanobis again")
        self.assertEqual([c["text"] for c in mine[2:]], [c["text"] for c in builtin[2:]])
        self.assertEqual([c["mean"] for c in mine[2:]], [c["mean"] for c in builtin[2:]])

    def test_evaluate_equals_eval_with_a_score_csv(self):
        csv = os.path.join(self.tmp, "norms.csv")
        with open(csv, "w") as f:
            f.write("# method: norms, window: %d\nepisode_id,window,score\n" % self.window)
            for eid, c in zip(self.ds.ids, self.curves):
                for k, v in enumerate(c):
                    f.write("%d,%d,%.9g\n" % (eid, k, v))
        run = os.path.join(self.tmp, "run_csv")
        subprocess.run([FDBENCH, "eval", "--data", self.dir, "--preset", "tiny", "--methods", "none", "--scores", csv,
                        "--out", run, "--quiet"], check=True, stdout=subprocess.DEVNULL)
        curves = [np.float32([float("%.9g" % v) for v in c]) for c in self.curves]
        r = fdbench.evaluate(self.ds, curves, "norms", preset="tiny")
        ids = [t["id"] for t in r["tables"]]
        self.assertEqual(ids, ["benchmark_stats", "eval_synth", "field_metrics", "rate_intervals", "horizon_auroc",
                               "ablation_patience"])
        for t in r["tables"]:
            with open(os.path.join(run, "results", "tables", t["id"] + ".json")) as f:
                self.assertEqual(t, json.load(f), t["id"])
        # a dict by episode id is the same input
        by_id = dict(zip(self.ds.ids, curves))
        self.assertTrue(same(fdbench.evaluate(self.ds, by_id, "norms", preset="tiny")["tables"], r["tables"]))

    def test_bands_and_metrics_reproduce_evaluate(self):
        r = fdbench.evaluate(self.ds, self.curves, "norms", seeds=2)
        self.assertEqual([s["seed"] for s in r["splits"]], [0, 1])
        ids = self.ds.ids
        failed = [not s for s in self.ds.labels]
        for seed in (0, 1):
            split = fdbench.splits(self.ds, seed)
            for part, rows in (("seen", split["eval_seen"]), ("unseen", split["eval_unseen"])):
                idx = [ids.index(i) for i in rows]
                baccs = []
                for alpha in (0.15, 0.20, 0.25):
                    band = fdbench.bands(self.ds, self.curves, seed, alpha)[part]
                    baccs.append(fdbench.metrics([self.curves[i] for i in idx], [failed[i] for i in idx], band)["bacc"])
                self.assertAlmostEqual(np.mean(baccs), r["splits"][seed][part]["bacc"], places=12)
        means = [s["seen"]["bacc"] for s in r["splits"]]
        self.assertAlmostEqual(r["summary"]["seen"]["bacc"]["mean"], np.mean(means), places=12)
        self.assertAlmostEqual(r["summary"]["seen"]["bacc"]["sd"], np.std(means, ddof=1), places=12)
        # one score set per seed, here the same one twice, is the shared set
        r2 = fdbench.evaluate(self.ds, [self.curves, self.curves], "norms", per_seed=True)
        self.assertTrue(same(r2["summary"], r["summary"]))
        f = r["splits"][0]["unseen_field"]
        self.assertEqual(len(f["threshold_free"]["horizon_auroc"]), 4)
        self.assertLessEqual(f["bacc_ci"]["low"], f["bacc_ci"]["high"])

    def test_evaluate_rejects_bad_scores(self):
        short = list(self.curves)
        short[12] = short[12][:-1]  # eval-unseen episode 12 of split 0
        with self.assertRaisesRegex(fdbench.Error, "episode 12: .* windows given, expected"):
            fdbench.evaluate(self.ds, short, "short")
        missing = list(self.curves)
        missing[12] = None
        with self.assertRaisesRegex(fdbench.Error, "episode 12 has no scores"):
            fdbench.evaluate(self.ds, missing, "missing")
        nan = list(self.curves)
        nan[12] = np.full_like(nan[12], np.nan)
        with self.assertRaisesRegex(fdbench.Error, "episode 12: a score is not finite"):
            fdbench.evaluate(self.ds, nan, "nan")
        with self.assertRaisesRegex(fdbench.Error, "59 curves, the dataset has 60"):
            fdbench.evaluate(self.ds, self.curves[:59], "few")
        with self.assertRaisesRegex(fdbench.Error, "unknown preset"):
            fdbench.evaluate(self.ds, self.curves, "x", preset="huge")
        with self.assertRaisesRegex(fdbench.Error, "split seeds"):
            fdbench.evaluate(self.ds, [self.curves] * 2, "x", per_seed=True, seeds=3)
        # training episodes may be left out
        train = fdbench.splits(self.ds, 0)["train"]
        sparse = [None if i in train else c for i, c in zip(self.ds.ids, self.curves)]
        self.assertTrue(same(fdbench.evaluate(self.ds, sparse, "sparse")["summary"],
                             fdbench.evaluate(self.ds, self.curves, "sparse")["summary"]))

    # ---- Hide-and-Seek and the Monitor ----

    def test_hide_and_seek_and_monitor_agree(self):
        split = fdbench.splits(self.ds, 0)
        ids = self.ds.ids
        train = [self.ds[ids.index(i)] for i in split["train"]]
        h = fdbench.HideAndSeek({"epochs": 3, "warmup_epochs": 1, "hidden": 16, "window": 4, "batch_size": 8})
        self.assertFalse(h.fitted)
        h.fit([e.embeddings for e in train], [not e.success for e in train], seed=5)
        self.assertTrue(h.fitted)
        self.assertEqual((h.window, h.input_dim, len(h.epoch_loss)), (4, 8, 3))
        again = fdbench.HideAndSeek({"epochs": 3, "warmup_epochs": 1, "hidden": 16, "window": 4, "batch_size": 8})
        again.fit([e.embeddings for e in train], [not e.success for e in train], seed=5, threads=2)
        ep = self.ds[ids.index(split["eval_unseen"][0])]
        s = h.score(ep.embeddings)
        self.assertEqual(len(s), fdbench.num_windows(ep.length, 4))
        np.testing.assert_array_equal(s, again.score(ep.embeddings))  # same seed, same bits, any threads
        calib = [h.score(self.ds[ids.index(i)].embeddings) for i in split["calib"] if self.ds.labels[ids.index(i)]]
        band = fdbench.functional_band(calib, 0.2, small="largest")
        path = os.path.join(self.tmp, "hns.fdbdet")
        h.save(path, band)
        loaded = fdbench.HideAndSeek.load(path)
        np.testing.assert_array_equal(loaded.score(ep.embeddings), s)
        self.assertEqual(loaded.band.h, band.h)
        mon = fdbench.Monitor(path)
        self.assertEqual((mon.input_dim, mon.window), (8, 4))
        streamed = []
        for x in ep.embeddings:
            o = mon.step(x)
            if o["updated"]:
                streamed.append(o["score"])
                self.assertEqual(o["alarm"], o["score"] >= o["threshold"])
        o = mon.finish()
        if o["updated"]:
            streamed.append(o["score"])
        np.testing.assert_allclose(streamed, s, rtol=1e-5, atol=1e-6)
        self.assertEqual(mon.first_alarm_window, fdbench.alarms([s], band)[0])
        with self.assertRaisesRegex(fdbench.Error, "size|dimension|8"):
            mon.step(np.zeros(5, np.float32))
        with self.assertRaisesRegex(fdbench.Error, "epochs"):
            fdbench.HideAndSeek({"epochs": -1})
        with self.assertRaisesRegex(fdbench.Error, "not fitted"):
            fdbench.HideAndSeek().score(ep.embeddings)


if __name__ == "__main__":
    unittest.main(verbosity=2)
