"""What the two detector examples share: the command line, the dataset (a folder, or a
synthetic one written with numpy), causal window features and the comparison table."""
import argparse
import os
import sys
import tempfile

import numpy as np

import fdbench

HERE = os.path.dirname(os.path.abspath(__file__))


def parse_args(description):
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("dataset", nargs="?", help="a dataset folder (fdbench collect, or a converted one)")
    ap.add_argument("--synthetic", action="store_true", help="write and use a small synthetic dataset instead")
    ap.add_argument("--seeds", type=int, default=1, help="split seeds (the paper: 3)")
    ap.add_argument("--builtin", default="mahalanobis,knn", help="built-in methods to compare with (comma separated)")
    ap.add_argument("--check", action="store_true", help="exit non-zero unless the detector beats chance (CI)")
    a = ap.parse_args()
    if bool(a.dataset) == a.synthetic:
        ap.error("give a dataset folder or --synthetic")
    return a


def open_dataset(args):
    if args.synthetic:
        sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "python"))
        from make_dataset import make_dataset
        path = os.path.join(tempfile.mkdtemp(prefix="fdbench_example_"), "synthetic")
        make_dataset(path, per_task=20)
        return fdbench.load_dataset(path)
    return fdbench.load_dataset(args.dataset)


def window_means(embeddings, window):
    """[N, d]: the mean embedding of each window of `window` steps (the last one may be short)."""
    t = len(embeddings)
    n = fdbench.num_windows(t, window)
    return np.stack([embeddings[k * window: min(t, (k + 1) * window)].mean(axis=0) for k in range(n)])


def causal_features(embeddings, window):
    """[N, d]: at window k, the mean of window means 0..k (uses nothing after window k)."""
    w = window_means(embeddings, window)
    return np.cumsum(w, axis=0) / np.arange(1, len(w) + 1)[:, None]


def compare(ds, rows, check_name=None, check=False):
    """Prints a Markdown table of each method's protocol rows; with check, asserts that
    `check_name` beats chance on the seen tasks."""
    print("| method | seen bACC | unseen bACC | seen TWA | unseen TWA |")
    print("|---|---|---|---|---|")
    for r in rows:
        s = r["summary"]
        cell = lambda part, m: "%.3f ± %.3f" % (s[part][m]["mean"], s[part][m]["sd"]) if s[part][m]["n"] > 1 \
            else "%.3f" % s[part][m]["mean"]
        print("| %s | %s | %s | %s | %s |" % (r["name"], cell("seen", "bacc"), cell("unseen", "bacc"),
                                            cell("seen", "twa"), cell("unseen", "twa")))
    if check:
        mine = [r for r in rows if r["name"] == check_name][0]["summary"]["seen"]["bacc"]["mean"]
        if not mine > 0.6:
            sys.exit("check: %s has seen bACC %.3f, expected > 0.6 on the synthetic drift" % (check_name, mine))


def evaluate_per_seed(ds, seeds, name, train_and_score):
    """The protocol's rows of an outside method trained per split seed: train_and_score(train,
    seed) gets the positions of split `seed`'s training episodes and returns one causal curve per
    episode of the dataset (dataset order)."""
    ids = ds.ids
    per_seed = []
    for seed in range(seeds):
        train = [ids.index(i) for i in fdbench.splits(ds, seed)["train"]]
        per_seed.append(train_and_score(train, seed))
    return fdbench.evaluate(ds, per_seed, name, per_seed=True, window=fdbench.default_window(ds))


def builtin_rows(ds, names, seeds):
    rows = []
    for m in [n for n in names.split(",") if n]:
        curves = [fdbench.score_builtin(ds, m, seed) for seed in range(seeds)]
        rows.append(fdbench.evaluate(ds, curves, m + " (built-in)", per_seed=True))
    return rows
