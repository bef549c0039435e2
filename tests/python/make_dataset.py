"""Writes a small synthetic rollout dataset with numpy alone, in the layout of
docs/rollout-format.md, for the Python module's tests and examples: 10 tasks, failures whose
embeddings drift along a fixed direction after their onset, successes with noise only.

    python3 tests/python/make_dataset.py OUT_DIR [--per-task N] [--seed S]
"""
import argparse
import json
import os

import numpy as np


def make_dataset(out, per_task=6, seed=0, dim=8, action_dim=7, tasks=10):
    rng = np.random.default_rng(seed)
    os.makedirs(out, exist_ok=False)
    direction = rng.normal(size=dim).astype(np.float32)
    direction /= np.linalg.norm(direction)
    episodes = []
    for task in range(tasks):
        for k in range(per_task):
            eid = task * per_task + k
            length = int(rng.integers(24, 41))
            success = bool(k % 2 == 0) if task % 3 else bool(k % 3 != 0)
            emb = (0.3 * rng.normal(size=(length, dim))).astype(np.float32)
            emb += 0.2 * task  # tasks differ in their mean
            onset = None
            if not success:
                onset = int(rng.integers(length // 4, length // 2))
                ramp = np.clip(np.arange(length) - onset, 0, None) / 6.0
                emb += (ramp[:, None] * direction[None, :]).astype(np.float32)
            actions = rng.uniform(-1, 1, size=(length, action_dim)).astype(np.float32)
            name = "ep_%06d" % eid
            os.makedirs(os.path.join(out, name))
            np.save(os.path.join(out, name, "embeddings.npy"), emb)
            np.save(os.path.join(out, name, "actions.npy"), actions)
            episodes.append({
                "id": eid, "task": task, "seed": eid, "success": success, "length": length,
                "onset_step": onset, "failure_type": "none" if success else "other", "video": "",
                "has_layers": False, "has_samples": False, "has_tokens": False, "dir": name,
            })
    manifest = {
        "schema_version": 1, "suite": "synthetic", "policy": "numpy", "embed_dim": dim,
        "action_dim": action_dim, "control_hz": 20,
        "tasks": [{"id": t, "name": "task%d" % t, "instruction": "do task %d" % t} for t in range(tasks)],
        "provenance": {"writer": "tests/python/make_dataset.py", "seed": seed},
        "episodes": episodes,
    }
    with open(os.path.join(out, "dataset.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    return manifest


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--per-task", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    make_dataset(a.out, a.per_task, a.seed)
