#!/usr/bin/env python3
"""Writes small synthetic recordings in the two public layouts for the replay tests.

  make_inputs.py openvla DIR [VARIANT]
  make_inputs.py pi0 DIR [VARIANT]

numpy arrays stand in for torch tensors. Values are dyadic rationals, so pooled means are
exact in float32 and the C++ test can check them with ==. The formulas are repeated in
tests/replay/replay_test.cc (OpenVlaHidden, Pi0Hidden, ...): change both together.
"""

import json
import os
import pickle
import sys

import numpy as np

D_OPENVLA = 16
K = 7
ACTIONS = ["dx", "dy", "dz", "droll", "dpitch", "dyaw", "dgripper"]
# (task, episode idx, success) of each OpenVLA episode; lengths are 6 + position
OPENVLA_EPISODES = [(0, 0, 1), (0, 1, 0), (1, 0, 0), (2, 3, 1)]

D_PI0, H_PI0, A_PI0, S_PI0, REPLAN = 8, 10, 7, 3, 5
# (task, episode idx, success, inferences); length = 5 * inferences - 2
PI0_EPISODES = [(0, 0, True, 2), (1, 0, False, 3), (1, 1, True, 4)]


def openvla_hidden(e, T, d=D_OPENVLA):
    t = np.arange(T)[:, None, None]
    k = np.arange(K)[None, :, None]
    j = np.arange(d)[None, None, :]
    return (e * 10 + t + j / 16 + k / 4).astype(np.float32)


def write_openvla(out, variant):
    os.makedirs(out, exist_ok=True)
    for e, (task, idx, succ) in enumerate(OPENVLA_EPISODES):
        T = 6 + e
        stem = f"task{task}--ep{idx}--succ{succ}"
        hs = openvla_hidden(e, T, D_OPENVLA // 2 if variant == "dim_mismatch" and e == 2 else
                            D_OPENVLA)
        if variant == "nan" and e == 1:
            hs[2, 3, 4] = np.nan
        rec = {"hidden_states": hs, "task_suite_name": "libero_10", "task_id": task,
               "task_description": f"do task {task}", "eposide_idx": idx,
               "episode_success": bool(succ), "mp4_path": stem + ".mp4"}
        if variant == "no_label" and e == 3:
            stem = f"task{task}--ep{idx}"
            del rec["episode_success"]
        with open(os.path.join(out, stem + ".pkl"), "wb") as f:
            pickle.dump(rec, f)
        rows = T - 1 if variant == "csv_rows" and e == 2 else T
        cols = [f"action/{a}" for a in ACTIONS]
        cols += [f"action/token_{k}_prob" for k in range(K)]
        cols += [f"action/token_{k}_entropy" for k in range(K)]
        cols += ["action/entropy_linkage.05", "action/total_var", "step"]
        if variant == "stats_differ" and e == 2:
            cols[-3] = "action/entropy_linkage.01"
        with open(os.path.join(out, stem + ".csv"), "w") as f:
            f.write(",".join(cols) + "\n")
            for t in range(rows):
                vals = [e + t * 0.5 + c * 0.125 for c in range(len(ACTIONS))]
                vals += [0.5 + k / 64 for k in range(K)]
                vals += [k / 8 + t / 2 for k in range(K)]
                vals += [0.25 * t + e, 0.01 * t, t]
                f.write(",".join(repr(float(v)) for v in vals) + "\n")
        if e == 0:
            with open(os.path.join(out, stem + ".mp4"), "wb") as f:
                f.write(b"not really a video")
    if variant == "duplicate":
        # the same task and episode index under the other label
        with open(os.path.join(out, "task0--ep1--succ0.pkl"), "rb") as f:
            rec = pickle.load(f)
        with open(os.path.join(out, "task0--ep1--succ1.pkl"), "wb") as f:
            pickle.dump(rec, f)
    if variant == "torch":
        # a pickle that holds a torch tensor: unpickling it imports torch._utils
        with open(os.path.join(out, "task0--ep0--succ1.pkl"), "wb") as f:
            f.write(b"ctorch._utils\n_rebuild_tensor_v2\n.")
    # a CSV without its pickle: no features (skipped, or an error with --csv-only error)
    with open(os.path.join(out, "task3--ep0--succ1.csv"), "w") as f:
        f.write(",".join(f"action/{a}" for a in ACTIONS) + "\n0,0,0,0,0,0,0\n")


def pi0_hidden(e, i):
    s = np.arange(S_PI0)[:, None, None]
    h = np.arange(H_PI0)[None, :, None]
    j = np.arange(D_PI0)[None, None, :]
    return (s * 1000 + e * 10 + i + h / 4 + j / 16).astype(np.float32)


def pi0_chunk(e, i):
    h = np.arange(H_PI0)[:, None]
    a = np.arange(A_PI0)[None, :]
    return (e + i * 0.5 + h / 8 + a / 64).astype(np.float32)


def write_pi0(out, variant):
    for e, (task, idx, succ, M) in enumerate(PI0_EPISODES):
        folder = os.path.join(out, f"episode_{e:03d}")
        os.makedirs(folder, exist_ok=True)
        meta = {"task_id": task, "task_description": f"pi0 task {task}", "episode_idx": idx,
                "success": succ, "length": REPLAN * M - 2}
        if variant == "no_label" and e == 1:
            del meta["success"]
        if variant == "length_mismatch" and e == 2:
            meta["length"] = REPLAN * M + 3
        if variant == "duplicate" and e == 2:
            meta["episode_idx"] = 0
        if e == 0:
            meta["video"] = "video.mp4"
            with open(os.path.join(folder, "video.mp4"), "wb") as f:
                f.write(b"fake")
        with open(os.path.join(folder, "meta.json"), "w") as f:
            json.dump(meta, f)
        for i in range(M):
            hs = pi0_hidden(e, i)
            if variant == "dim_mismatch" and e == 2:
                hs = hs[:, :, :D_PI0 // 2]
            if variant == "nan" and e == 1 and i == 1:
                hs[-1, 0, 0] = np.inf
            rec = {"actions": pi0_chunk(e, i), "hidden_states": hs,
                   "step": np.int64(REPLAN * i)}
            if e == 1:  # pickled records, numpy arrays in place of torch tensors
                with open(os.path.join(folder, f"inference_{i:04d}.pkl"), "wb") as f:
                    pickle.dump(rec, f)
            else:
                np.savez(os.path.join(folder, f"inference_{i:04d}.npz"), **rec)


def main():
    layout, out = sys.argv[1], sys.argv[2]
    variant = sys.argv[3] if len(sys.argv) > 3 else "ok"
    {"openvla": write_openvla, "pi0": write_pi0}[layout](out, variant)


if __name__ == "__main__":
    main()
