"""An outside failure detector in PyTorch (a small GRU over window-mean embeddings), evaluated
by fdbench's protocol beside the built-in methods (docs/python.md). Needs torch (not packaged in
Debian 12: pip install torch); without it the script exits 77, which ctest counts as skipped.

The GRU reads the window means in order, so its score at window k depends on windows 0..k
only (causal). It is trained per split seed on that split's training episodes, each window
labelled with its trajectory's outcome (failures are 1), classes balanced.

    PYTHONPATH=build/python python3 examples/python/torch_detector.py DATASET [--seeds 3]
    PYTHONPATH=build/python python3 examples/python/torch_detector.py --synthetic
"""
import sys

import numpy as np

try:
    import torch
except ImportError:
    print("torch_detector: torch is not importable here (pip install torch); skipped")
    sys.exit(77)

import fdbench
from example_common import builtin_rows, compare, evaluate_per_seed, open_dataset, parse_args, window_means


class Gru(torch.nn.Module):
    def __init__(self, d, hidden=32):
        super().__init__()
        self.gru = torch.nn.GRU(d, hidden, batch_first=True)
        self.head = torch.nn.Linear(hidden, 1)

    def forward(self, x):  # x [1, N, d] -> [N] scores in (0, 1)
        h, _ = self.gru(x)
        return torch.sigmoid(self.head(h)).reshape(-1)


def fit(seqs, failed, seed, epochs=30):
    torch.manual_seed(seed)
    x_all = np.concatenate(seqs)
    mean, scale = x_all.mean(axis=0), x_all.std(axis=0) + 1e-6
    model = Gru(x_all.shape[1])
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    pos = float(np.mean(failed))
    rng = np.random.default_rng(seed)
    for _ in range(epochs):
        for i in rng.permutation(len(seqs)):
            x = torch.from_numpy(((seqs[i] - mean) / scale).astype(np.float32))[None]
            s = model(x)
            y = torch.full_like(s, 1.0 if failed[i] else 0.0)
            w = 0.5 / pos if failed[i] else 0.5 / (1 - pos)
            loss = w * torch.nn.functional.binary_cross_entropy(s, y)
            opt.zero_grad()
            loss.backward()
            opt.step()

    def score(seq):
        with torch.no_grad():
            return model(torch.from_numpy(((seq - mean) / scale).astype(np.float32))[None]).numpy().astype(np.float32)
    return score


def main():
    args = parse_args(__doc__.splitlines()[0])
    ds = open_dataset(args)
    window = fdbench.default_window(ds)
    seqs = [window_means(ds[i].embeddings, window) for i in range(len(ds))]

    def train_and_score(train, seed):
        score = fit([seqs[i] for i in train], [not ds.labels[i] for i in train], seed)
        return [score(s) for s in seqs]

    mine = evaluate_per_seed(ds, args.seeds, "GRU (PyTorch)", train_and_score)
    compare(ds, [mine] + builtin_rows(ds, args.builtin, args.seeds), mine["name"], args.check)


if __name__ == "__main__":
    main()
