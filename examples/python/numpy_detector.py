"""An outside failure detector in plain numpy, evaluated by fdbench's protocol beside the
built-in methods (docs/python.md).

The detector: logistic regression on the running mean of window-mean embeddings, trained per
split seed on that split's training episodes with every window labelled by its trajectory's
outcome (failures are 1). Its score at window k uses windows 0..k only, so it is causal, as the
protocol requires.

    PYTHONPATH=build/python python3 examples/python/numpy_detector.py DATASET [--seeds 3]
    PYTHONPATH=build/python python3 examples/python/numpy_detector.py --synthetic
"""
import numpy as np

import fdbench
from example_common import builtin_rows, causal_features, compare, evaluate_per_seed, open_dataset, parse_args


def fit_logistic(x, y, l2=1e-2, steps=500, lr=0.5):
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-6
    z = (x - mean) / scale
    w, b = np.zeros(x.shape[1]), 0.0
    pos = y.mean()
    weight = np.where(y > 0, 0.5 / pos, 0.5 / (1 - pos))  # balanced classes
    for _ in range(steps):
        p = 1 / (1 + np.exp(-(z @ w + b)))
        g = weight * (p - y) / len(y)
        w -= lr * (z.T @ g + l2 * w)
        b -= lr * g.sum()
    return lambda f: 1 / (1 + np.exp(-(((f - mean) / scale) @ w + b)))


def main():
    args = parse_args(__doc__.splitlines()[0])
    ds = open_dataset(args)
    window = fdbench.default_window(ds)
    feats = [causal_features(ds[i].embeddings, window) for i in range(len(ds))]

    def train_and_score(train, seed):
        x = np.concatenate([feats[i] for i in train])
        y = np.concatenate([np.full(len(feats[i]), 0.0 if ds.labels[i] else 1.0) for i in train])
        score = fit_logistic(x, y)
        return [score(f).astype(np.float32) for f in feats]

    mine = evaluate_per_seed(ds, args.seeds, "logistic regression (numpy)", train_and_score)
    compare(ds, [mine] + builtin_rows(ds, args.builtin, args.seeds), mine["name"], args.check)


if __name__ == "__main__":
    main()
