#!/usr/bin/env python3
"""Convert recorded real-VLA rollouts into fdbench's dataset schema (docs/rollout-format.md).

Layouts (docs/real-data.md describes each one field by field):

  openvla  IN/task{id}--ep{idx}--succ{0|1}.pkl/.csv/.mp4, as the public OpenVLA-on-LIBERO
           recorder writes them: the pickle holds hidden_states (T, 7, d) and metadata, the
           CSV one row per step with actions and per-token probabilities and entropies.
  pi0      IN/<episode>/meta.json plus IN/<episode>/inference_NNNN.npz (or .pkl), one per
           policy inference, holding the executed chunk `actions` (H, A) and the pre-velocity
           `hidden_states` (S denoising steps, H, D). Aligned per executed step.
  rewrite  IN is a dataset in our schema; it is read with numpy and written again (a check that
           a dataset survives numpy, and the converter's writer, unchanged).

Usage:
  convert_safe.py openvla IN OUT [--pool mean|max|last|none] [--csv-only skip|error] ...
  convert_safe.py pi0 IN OUT [--pool mean|max|last|step] [--replan 5] ...
  convert_safe.py rewrite IN OUT

Every problem with the input is an error that names the file and the field; the exit status
is 1 and OUT is not published (no dataset.json; what was written is removed). Needs numpy;
torch is imported only when a pickle holds torch tensors.
"""

import argparse
import csv
import datetime
import json
import os
import pickle
import platform
import re
import secrets
import shutil
import sys

import numpy as np

SCHEMA_VERSION = 1
ACTION_COLUMNS = ["action/dx", "action/dy", "action/dz", "action/droll", "action/dpitch",
                  "action/dyaw", "action/dgripper"]
NUM_TOKENS = 7
TOKEN_PROB = "action/token_{}_prob"
TOKEN_ENTROPY = "action/token_{}_entropy"
# with 10 samples per step the recorder adds these per-step statistics of its samples; the
# ones present are stored as sample_stats.npy [T, S] with their names in sample_stat_names
# (cluster-entropy at eps 0.01 / 0.05 scores from the entropy_linkage columns)
SAMPLE_STAT_COLUMNS = ["action/total_var", "action/general_var", "action/pos_var",
                       "action/rot_var", "action/gripper_var", "action/entropy_linkage.01",
                       "action/entropy_linkage.05"]
OPENVLA_NAME = re.compile(r"^task(\d+)--ep(\d+)(?:--succ([01]))?$")
FAILURE_TYPES = ["none", "drop", "wrong-object", "collision", "stuck", "goal-violation", "other"]


class ConvertError(Exception):
    """Bad input: the message names the file and the field."""


def fail(path, field, what):
    raise ConvertError(f"{path}: {field}: {what}")


def warn(msg):
    print(f"convert_safe.py: warning: {msg}", file=sys.stderr)


# --- values ---------------------------------------------------------------------------------

def to_numpy(x, path, field):
    """A numpy array from a numpy array, a torch tensor (any float dtype) or a nested list."""
    if isinstance(x, np.ndarray):
        return x
    if type(x).__module__.split(".")[0] == "torch":
        # torch is already imported here: unpickling the tensor did it
        return x.detach().cpu().float().numpy()
    if isinstance(x, (list, tuple)):
        try:
            return np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError) as e:
            fail(path, field, f"not a numeric array ({e})")
    fail(path, field, f"expected an array or tensor, got {type(x).__name__}")


def as_f32(x, path, field, rank=None):
    a = to_numpy(x, path, field)
    if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
        fail(path, field, f"expected a real numeric array, got dtype {a.dtype}")
    if rank is not None and a.ndim != rank:
        fail(path, field, f"expected rank {rank}, got shape {list(a.shape)}")
    check_finite(a, path, field)
    return np.ascontiguousarray(a, dtype="<f4")


def check_finite(a, path, field):
    if np.issubdtype(a.dtype, np.floating):
        bad = ~np.isfinite(a)
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            v = a[idx]
            kind = "NaN" if np.isnan(v) else "Inf"
            fail(path, field, f"{kind} at {list(idx)} (values must be finite)")


def as_label(v, path, field):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)) and int(v) in (0, 1):
        return bool(v)
    if type(v).__module__.split(".")[0] == "torch" and getattr(v, "numel", lambda: 0)() == 1:
        return as_label(v.item(), path, field)
    fail(path, field, f"success label must be a bool or 0/1, got {v!r}")


def as_int(v, path, field):
    if isinstance(v, (bool, np.bool_)):
        fail(path, field, f"must be an integer, got {v!r}")
    if isinstance(v, (int, np.integer)):
        return int(v)
    if type(v).__module__.split(".")[0] == "torch" and getattr(v, "numel", lambda: 0)() == 1:
        return as_int(v.item(), path, field)
    fail(path, field, f"must be an integer, got {v!r}")


def load_pickle(path):
    """A pickle (or torch.save archive); torch is imported only if the file needs it."""
    with open(path, "rb") as f:
        head = f.read(4)
        f.seek(0)
        try:
            if head.startswith(b"PK"):  # torch.save's zip archive
                try:
                    import torch  # noqa: PLC0415 (only for files that need it)
                except ImportError:
                    fail(path, "pickle", "is a torch.save archive but torch is not installed")
                try:
                    return torch.load(path, map_location="cpu", weights_only=False)
                except TypeError:  # torch < 1.13 has no weights_only
                    return torch.load(path, map_location="cpu")
            return pickle.load(f)
        except ModuleNotFoundError as e:
            if (e.name or "").split(".")[0] == "torch":
                fail(path, "pickle", "holds torch tensors but torch is not installed "
                     "(install torch, or re-save the arrays as numpy)")
            fail(path, "pickle", f"needs module {e.name!r} to load")
        except ConvertError:
            raise
        except Exception as e:  # noqa: BLE001 (any unpickling failure is bad input)
            fail(path, "pickle", f"cannot load: {type(e).__name__}: {e}")


# --- the writer -----------------------------------------------------------------------------

class DatasetWriter:
    """Writes a dataset the way core::DatasetWriter does: each episode's arrays go into
    OUT/.tmp_ep_NNNNNN_<random>/, which is renamed to OUT/ep_NNNNNN/; the manifest is written
    last, through OUT/dataset.json.tmp and a rename, so OUT is a dataset only once complete.
    abort() removes everything this writer made."""

    def __init__(self, out, info):
        self.out = out
        self.info = dict(info)
        self.episodes = []
        self.made = []  # paths this writer created, removed by abort()
        self.created_out = False
        if os.path.exists(out):
            if not os.path.isdir(out):
                fail(out, "output", "exists and is not a folder")
            if os.listdir(out):
                fail(out, "output", "folder exists and is not empty (choose a new folder)")
        else:
            os.makedirs(out)
            self.created_out = True
        for key in ("suite", "policy"):
            if not isinstance(info.get(key), str) or not info[key]:
                fail(out, key, "must be a non-empty string")
        ids = [t["id"] for t in info["tasks"]]
        if len(set(ids)) != len(ids):
            fail(out, "tasks", f"duplicate task ids in {ids}")

    def add_video(self, ep_id, src):
        """Copies (or hard-links) a video into OUT/videos/; returns its manifest path."""
        rel = f"videos/ep_{ep_id:06d}.mp4"
        dst = os.path.join(self.out, rel)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        if os.path.join(self.out, "videos") not in self.made:
            self.made.append(os.path.join(self.out, "videos"))
        try:
            os.link(src, dst)
        except OSError:
            shutil.copyfile(src, dst)
        return rel

    def write(self, ep, source):
        """ep: dict with id, task, success, length, arrays; source names the input in errors."""
        info = self.info
        T, d, A = ep["length"], info["embed_dim"], info["action_dim"]
        where = source

        def shape(name, arr, want):
            ok = arr.ndim == len(want) and all(w is None or s == w for s, w in zip(arr.shape, want))
            if not ok:
                w = ["any" if x is None else x for x in want]
                fail(where, name, f"shape {list(arr.shape)} disagrees with {w}")
            if arr.dtype != np.dtype("<f4") and name != "inference_steps":
                fail(where, name, f"dtype {arr.dtype}, expected float32")
            if np.issubdtype(arr.dtype, np.floating):
                check_finite(arr, where, name)

        if any(e["id"] == ep["id"] for e in self.episodes):
            fail(where, "id", f"duplicate episode id {ep['id']}")
        if ep["task"] not in [t["id"] for t in info["tasks"]]:
            fail(where, "task", f"task id {ep['task']} is not in the task list")
        shape("embeddings", ep["embeddings"], (T, d))
        shape("actions", ep["actions"], (T, A))
        arrays = {"embeddings": ep["embeddings"], "actions": ep["actions"]}
        if ep.get("layers") is not None:
            shape("layers", ep["layers"], (T, None, d))
            arrays["layers"] = ep["layers"]
        if ep.get("samples") is not None:
            s = ep["samples"]
            shape("samples", s, (None, None, None, A))
            steps = np.ascontiguousarray(ep["inference_steps"], dtype="<i4")
            if steps.shape != (s.shape[0],):
                fail(where, "inference_steps",
                     f"shape {list(steps.shape)} but samples has M = {s.shape[0]}")
            if steps.size and (steps.min() < 0 or steps.max() >= T):
                fail(where, "inference_steps", f"values outside [0, {T})")
            arrays["samples"] = s
            arrays["inference_steps"] = steps
        if ep.get("token_prob") is not None:
            shape("token_prob", ep["token_prob"], (T, None))
            shape("token_entropy", ep["token_entropy"], (T, ep["token_prob"].shape[1]))
            arrays["token_prob"] = ep["token_prob"]
            arrays["token_entropy"] = ep["token_entropy"]
        if ep.get("sample_stats") is not None:
            names = self.info.get("sample_stat_names") or []
            shape("sample_stats", ep["sample_stats"], (T, len(names)))
            arrays["sample_stats"] = ep["sample_stats"]
        onset = ep.get("onset_step")
        failure_type = ep.get("failure_type", "none")
        if failure_type not in FAILURE_TYPES:
            fail(where, "failure_type", f"unknown failure type {failure_type!r}")
        if ep["success"] and (onset is not None or failure_type != "none"):
            fail(where, "onset_step", "a success has no failure onset or type")
        if onset is not None and not 0 <= onset < T:
            fail(where, "onset_step", f"{onset} is outside [0, {T})")

        name = f"ep_{ep['id']:06d}"
        tmp = os.path.join(self.out, f".tmp_{name}_{secrets.token_hex(8)}")
        os.mkdir(tmp)
        self.made.append(tmp)
        for key, arr in arrays.items():
            np.save(os.path.join(tmp, key + ".npy"), np.ascontiguousarray(arr), allow_pickle=False)
        final = os.path.join(self.out, name)
        os.rename(tmp, final)
        self.made[-1] = final
        meta = {
            "id": int(ep["id"]), "task": int(ep["task"]), "seed": int(ep.get("seed", 0)),
            "success": bool(ep["success"]), "length": int(T),
            "onset_step": None if onset is None else int(onset),
            "failure_type": failure_type, "video": ep.get("video", ""),
            "has_layers": "layers" in arrays, "has_samples": "samples" in arrays,
            "has_tokens": "token_prob" in arrays, "dir": name}
        if "sample_stats" in arrays:
            meta["has_sample_stats"] = True  # written only when true, as core::DatasetWriter
        self.episodes.append(meta)

    def finish(self):
        manifest = {
            "schema_version": SCHEMA_VERSION, "suite": self.info["suite"],
            "policy": self.info["policy"], "embed_dim": int(self.info["embed_dim"]),
            "action_dim": int(self.info["action_dim"]),
            "control_hz": int(self.info["control_hz"]), "tasks": self.info["tasks"],
            "provenance": self.info["provenance"],
            "episodes": sorted(self.episodes, key=lambda e: e["id"])}
        if self.info.get("sample_stat_names"):
            manifest["sample_stat_names"] = list(self.info["sample_stat_names"])
        tmp = os.path.join(self.out, "dataset.json.tmp")
        self.made.append(tmp)
        with open(tmp, "w") as f:
            json.dump(manifest, f, indent=2)
            f.write("\n")
        os.rename(tmp, os.path.join(self.out, "dataset.json"))
        self.made = []

    def abort(self):
        if self.created_out:
            shutil.rmtree(self.out, ignore_errors=True)
            return
        for p in reversed(self.made):
            if os.path.isdir(p):
                shutil.rmtree(p, ignore_errors=True)
            elif os.path.exists(p):
                os.remove(p)


def provenance(layout, indir, extra):
    p = {"converter": "scripts/convert_safe.py", "layout": layout,
         "source": os.path.abspath(indir),
         "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
         "machine": platform.node()}
    p.update(extra)
    return p


def pool_tokens(hs, how):
    """(T, K, d) -> (T, d) over the token axis, accumulated in float64."""
    if how == "mean":
        return hs.mean(axis=1, dtype=np.float64).astype("<f4")
    if how == "max":
        return hs.max(axis=1).astype("<f4")
    if how == "last":
        return np.ascontiguousarray(hs[:, -1, :], dtype="<f4")
    raise AssertionError(how)


def task_list(descriptions, path_of):
    tasks = []
    for tid in sorted(descriptions):
        texts = sorted(descriptions[tid] - {""})
        if len(texts) > 1:
            fail(path_of[tid], "task_description",
                 f"task {tid} has several descriptions: {texts}")
        tasks.append({"id": tid, "name": f"task{tid}", "instruction": texts[0] if texts else ""})
    return tasks


# --- OpenVLA on LIBERO ----------------------------------------------------------------------

def read_csv(path):
    """Returns (columns, rows as float64 array, column index)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            fail(path, "header", "empty CSV")
        rows = []
        for n, row in enumerate(reader):
            if not row:
                continue
            if len(row) != len(header):
                fail(path, f"row {n}", f"has {len(row)} fields, the header has {len(header)}")
            rows.append(row)
    return header, rows


def csv_columns(path, header, rows, names):
    idx = {c: i for i, c in enumerate(header)}
    out = np.empty((len(rows), len(names)), dtype=np.float64)
    for j, name in enumerate(names):
        col = idx[name]
        for i, row in enumerate(rows):
            try:
                out[i, j] = float(row[col])
            except ValueError:
                fail(path, name, f"row {i}: {row[col]!r} is not a number")
            if not np.isfinite(out[i, j]):
                fail(path, name, f"row {i}: {row[col]} (values must be finite)")
    return out


def scan_openvla(indir):
    """{(task, idx): {"stem", "succ", "pkl", "csv", "mp4"}} from the file names."""
    found = {}
    for fname in sorted(os.listdir(indir)):
        stem, ext = os.path.splitext(fname)
        if ext not in (".pkl", ".csv", ".mp4"):
            continue
        m = OPENVLA_NAME.match(stem)
        if not m:
            warn(f"{os.path.join(indir, fname)}: ignored: the name is not "
                 "task{id}--ep{idx}--succ{0|1}")
            continue
        key = (int(m.group(1)), int(m.group(2)))
        entry = found.setdefault(key, {"stem": stem, "succ": m.group(3)})
        if entry["stem"] != stem:
            fail(os.path.join(indir, fname), "file name",
                 f"duplicate episode id: task {key[0]} episode {key[1]} is also "
                 f"{os.path.join(indir, entry['stem'])}{ext if ext in entry else ''}.*")
        entry[ext[1:]] = os.path.join(indir, fname)
    return found


def convert_openvla(args):
    indir = args.input
    found = scan_openvla(indir)
    if not found:
        fail(indir, "input", "no task{id}--ep{idx}--succ{0|1}.pkl/.csv files")
    keys = []
    for key in sorted(found):
        e = found[key]
        if "pkl" not in e:
            if "csv" not in e:
                continue  # a video alone
            where = e["csv"]
            if args.csv_only == "error":
                fail(where, "hidden_states", "CSV without a pickle: no embeddings to convert")
            warn(f"{where}: skipped: a CSV without its pickle has no embeddings")
            continue
        if "csv" not in e:
            fail(e["pkl"], "csv", f"missing {os.path.join(indir, e['stem'])}.csv "
                 "(actions and token statistics come from it)")
        keys.append(key)
    if not keys:
        fail(indir, "input", "no episode has both a pickle and a CSV")

    writer = None
    stat_names, stat_from = None, None  # the sample-statistics columns, from the first CSV with any
    sources = []
    descriptions, path_of = {}, {}
    first_dim = None  # (d, file)
    suite_names = set()
    # first pass: metadata only would need every pickle twice; instead episodes are written as
    # they come and the whole output is removed on the first error
    try:
        for new_id, key in enumerate(keys):
            e = found[key]
            pkl, csv_path = e["pkl"], e["csv"]
            rec = load_pickle(pkl)
            if not isinstance(rec, dict):
                fail(pkl, "pickle", f"expected a dict, got {type(rec).__name__}")
            if "hidden_states" not in rec:
                fail(pkl, "hidden_states", "missing field")
            hs = as_f32(rec["hidden_states"], pkl, "hidden_states", rank=3)
            T, K, d = hs.shape
            if K != NUM_TOKENS:
                warn(f"{pkl}: hidden_states has {K} token positions (OpenVLA has {NUM_TOKENS})")
            if first_dim is None:
                first_dim = (d, K, pkl)
            elif d != first_dim[0]:
                fail(pkl, "hidden_states", f"embedding dimensions differ between episodes: "
                     f"d = {d} here but {first_dim[0]} in {first_dim[2]}")
            elif args.pool == "none" and K != first_dim[1]:
                fail(pkl, "hidden_states", f"{K} token positions here but {first_dim[1]} in "
                     f"{first_dim[2]} (--pool none keeps them as layers)")
            # ids and labels: the file name and the pickle must agree
            if "task_id" in rec and as_int(rec["task_id"], pkl, "task_id") != key[0]:
                fail(pkl, "task_id", f"{rec['task_id']} disagrees with the file name (task {key[0]})")
            idx_field = "eposide_idx" if "eposide_idx" in rec else "episode_idx"
            if idx_field in rec and as_int(rec[idx_field], pkl, idx_field) != key[1]:
                fail(pkl, idx_field, f"{rec[idx_field]} disagrees with the file name "
                     f"(episode {key[1]})")
            success = None
            if "episode_success" in rec:
                success = as_label(rec["episode_success"], pkl, "episode_success")
            if e["succ"] is not None:
                from_name = e["succ"] == "1"
                if success is not None and success != from_name:
                    fail(pkl, "episode_success", f"{success} disagrees with the file name "
                         f"(succ{e['succ']})")
                success = from_name
            if success is None:
                fail(pkl, "episode_success", "missing success label (neither the pickle nor "
                     "the file name's --succ{0|1} gives one)")
            descriptions.setdefault(key[0], set()).add(str(rec.get("task_description", "")))
            path_of.setdefault(key[0], pkl)
            if "task_suite_name" in rec:
                suite_names.add(str(rec["task_suite_name"]))

            header, rows = read_csv(csv_path)
            if len(rows) != T:
                fail(csv_path, "rows", f"array lengths disagree: {len(rows)} CSV rows but "
                     f"hidden_states in {pkl} has T = {T}")
            missing = [c for c in ACTION_COLUMNS if c not in header]
            if missing:
                fail(csv_path, missing[0], "missing column")
            actions = csv_columns(csv_path, header, rows, ACTION_COLUMNS).astype("<f4")
            probs = [TOKEN_PROB.format(k) for k in range(NUM_TOKENS)]
            ents = [TOKEN_ENTROPY.format(k) for k in range(NUM_TOKENS)]
            have = [c for c in probs + ents if c in header]
            token_prob = token_entropy = None
            if have:
                lacking = [c for c in probs + ents if c not in header]
                if lacking:
                    fail(csv_path, lacking[0], "missing column (the other token columns exist)")
                token_prob = csv_columns(csv_path, header, rows, probs).astype("<f4")
                token_entropy = csv_columns(csv_path, header, rows, ents).astype("<f4")
            stat_cols = [c for c in SAMPLE_STAT_COLUMNS if c in header]
            sample_stats = None
            if stat_cols:
                if stat_names is None:
                    stat_names, stat_from = stat_cols, csv_path
                elif stat_cols != stat_names:
                    fail(csv_path, "columns", f"sample statistics {stat_cols} differ from "
                         f"{stat_names} in {stat_from}")
                sample_stats = csv_columns(csv_path, header, rows, stat_cols).astype("<f4")

            if writer is None:
                writer = DatasetWriter(args.output, {
                    "suite": args.suite, "policy": args.policy, "embed_dim": d,
                    "action_dim": len(ACTION_COLUMNS), "control_hz": args.control_hz,
                    "tasks": [], "provenance": {}})
            if stat_names is not None:
                writer.info["sample_stat_names"] = stat_names
            ep = {"id": new_id, "task": key[0], "success": success, "length": T,
                  "actions": actions, "token_prob": token_prob, "token_entropy": token_entropy,
                  "sample_stats": sample_stats}
            if args.pool == "none":
                ep["embeddings"] = pool_tokens(hs, "mean")
                ep["layers"] = hs
            else:
                ep["embeddings"] = pool_tokens(hs, args.pool)
            if "mp4" in e and not args.no_videos:
                ep["video"] = writer.add_video(new_id, e["mp4"])
            # the task list is only known at the end; the writer checks ids then
            writer.info["tasks"] = [{"id": t} for t in sorted(descriptions)]
            writer.write(ep, pkl)
            sources.append({"id": new_id, "task_id": key[0], "episode_idx": key[1],
                            "source": e["stem"]})
            del hs, rec, ep
        writer.info["tasks"] = task_list(descriptions, path_of)
        writer.info["provenance"] = provenance("openvla", indir, {
            "pool": args.pool, "task_suite_name": sorted(suite_names),
            "sample_statistics": stat_names or [], "episodes": sources})
        writer.finish()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    return writer


# --- pi0 ------------------------------------------------------------------------------------

INFERENCE_NAME = re.compile(r"^inference_(\d+)\.(npz|pkl)$")


def load_inference(path):
    if path.endswith(".npz"):
        try:
            with np.load(path, allow_pickle=False) as z:
                return {k: z[k] for k in z.files}
        except Exception as e:  # noqa: BLE001
            fail(path, "npz", f"cannot load: {type(e).__name__}: {e}")
    rec = load_pickle(path)
    if not isinstance(rec, dict):
        fail(path, "pickle", f"expected a dict, got {type(rec).__name__}")
    return rec


def convert_pi0(args):
    indir = args.input
    r = args.replan
    if r < 1:
        fail("--replan", "value", "must be >= 1")
    folders = sorted(f for f in os.listdir(indir) if os.path.isdir(os.path.join(indir, f)))
    if not folders:
        fail(indir, "input", "no episode folders (IN/<episode>/meta.json + inference_NNNN.npz)")
    # metadata first (small): labels, ids and duplicates fail before any array is read
    metas = []
    seen = {}
    for folder in folders:
        path = os.path.join(indir, folder, "meta.json")
        if not os.path.exists(path):
            fail(path, "meta.json", "missing file")
        try:
            with open(path) as f:
                meta = json.load(f)
        except json.JSONDecodeError as e:
            fail(path, "meta.json", f"JSON syntax error: {e}")
        if not isinstance(meta, dict):
            fail(path, "meta.json", "must be a JSON object")
        known = {"task_id", "task_description", "episode_idx", "success", "length", "video"}
        for k in meta:
            if k not in known:
                fail(path, k, f"unknown key (known: {sorted(known)})")
        for k in ("task_id", "episode_idx"):
            if k not in meta:
                fail(path, k, "missing field")
            if not isinstance(meta[k], int) or isinstance(meta[k], bool) or meta[k] < 0:
                fail(path, k, f"must be an integer >= 0, got {meta[k]!r}")
        if "success" not in meta:
            fail(path, "success", "missing success label")
        meta["success"] = as_label(meta["success"], path, "success")
        key = (meta["task_id"], meta["episode_idx"])
        if key in seen:
            fail(path, "episode_idx", f"duplicate episode id: task {key[0]} episode {key[1]} "
                 f"is also {seen[key]}")
        seen[key] = path
        inf = {}
        for fname in os.listdir(os.path.join(indir, folder)):
            m = INFERENCE_NAME.match(fname)
            if m:
                i = int(m.group(1))
                if i in inf:
                    fail(os.path.join(indir, folder, fname), "file name",
                         f"inference {i} is also {inf[i]}")
                inf[i] = os.path.join(indir, folder, fname)
        M = len(inf)
        if sorted(inf) != list(range(M)):
            missing = sorted(set(range(max(inf) + 1)) - set(inf)) if inf else [0]
            fail(os.path.join(indir, folder), "inference_NNNN",
                 f"inference records must be numbered 0..M-1; missing {missing[:5]}")
        T = meta.get("length", r * M)
        if not isinstance(T, int) or isinstance(T, bool) or T < 0:
            fail(path, "length", f"must be an integer >= 0, got {T!r}")
        if not r * (M - 1) < T <= r * M and not (M == 0 and T == 0):
            fail(path, "length", f"array lengths disagree: {M} inferences replanning every {r} "
                 f"steps cover {r * (M - 1) + 1}..{r * M} steps, but length is {T}")
        metas.append((key, folder, path, meta, [inf[i] for i in range(M)], T))
    metas.sort(key=lambda x: x[0])

    writer = None
    descriptions, path_of = {}, {}
    ref = None  # (D, A, H, N, file) of the first inference
    sources = []
    has_sampled = None
    try:
        for new_id, (key, folder, mpath, meta, files, T) in enumerate(metas):
            descriptions.setdefault(key[0], set()).add(str(meta.get("task_description", "")))
            path_of.setdefault(key[0], mpath)
            emb_rows, act_rows, samples, steps = [], [], [], []
            for i, path in enumerate(files):
                rec = load_inference(path)
                for k in ("actions", "hidden_states"):
                    if k not in rec:
                        fail(path, k, "missing field")
                chunk = as_f32(rec["actions"], path, "actions", rank=2)
                hs = as_f32(rec["hidden_states"], path, "hidden_states", rank=3)
                H, A = chunk.shape
                S, Hh, D = hs.shape
                if "step" in rec and as_int(np.asarray(rec["step"]).item(), path, "step") != r * i:
                    fail(path, "step", f"{rec['step']} but inference {i} replanning every {r} "
                         f"steps starts at step {r * i}")
                sampled = rec.get("sampled_actions")
                if has_sampled is None:
                    has_sampled = sampled is not None
                elif has_sampled != (sampled is not None):
                    fail(path, "sampled_actions", "present in some inference records, absent in "
                         "others")
                if sampled is not None:
                    sampled = as_f32(sampled, path, "sampled_actions", rank=3)
                    if sampled.shape[1:] != (H, A):
                        fail(path, "sampled_actions", f"shape {list(sampled.shape)} but the "
                             f"chunk is {[H, A]}")
                else:
                    sampled = chunk[None]
                N = sampled.shape[0]
                if ref is None:
                    ref = (D, A, H, N, path)
                else:
                    if D != ref[0]:
                        fail(path, "hidden_states", f"embedding dimensions differ between "
                             f"episodes: D = {D} here but {ref[0]} in {ref[4]}")
                    for name, v, w in (("actions", A, ref[1]), ("actions", H, ref[2]),
                                       ("sampled_actions", N, ref[3])):
                        if v != w:
                            fail(path, name, f"shape disagrees with {ref[4]} ({v} vs {w})")
                n_exec = min(r, T - r * i)
                if H < n_exec:
                    fail(path, "actions", f"array lengths disagree: chunk has {H} rows but "
                         f"{n_exec} steps are executed from it")
                if args.pool == "step" and Hh < n_exec:
                    fail(path, "hidden_states", f"array lengths disagree: {Hh} rows but {n_exec} "
                         "steps are executed from this inference")
                final = hs[-1]  # the last denoising step
                if args.pool == "step":
                    emb_rows.append(final[:n_exec])
                else:
                    v = pool_tokens(final[None], args.pool)[0]
                    emb_rows.append(np.repeat(v[None], n_exec, axis=0))
                act_rows.append(chunk[:n_exec])
                samples.append(sampled)
                steps.append(r * i)
            if ref is None:
                fail(mpath, "inference_NNNN", "no inference records in any episode")
            D, A = ref[0], ref[1]
            if writer is None:
                writer = DatasetWriter(args.output, {
                    "suite": args.suite, "policy": args.policy, "embed_dim": D, "action_dim": A,
                    "control_hz": args.control_hz, "tasks": [], "provenance": {}})
            ep = {"id": new_id, "task": key[0], "success": meta["success"], "length": T,
                  "embeddings": np.ascontiguousarray(np.concatenate(emb_rows), dtype="<f4")
                  if emb_rows else np.zeros((0, D), "<f4"),
                  "actions": np.ascontiguousarray(np.concatenate(act_rows), dtype="<f4")
                  if act_rows else np.zeros((0, A), "<f4"),
                  "samples": np.ascontiguousarray(np.stack(samples), dtype="<f4")
                  if samples else np.zeros((0, ref[3], ref[2], A), "<f4"),
                  "inference_steps": np.asarray(steps, dtype="<i4")}
            video = meta.get("video")
            if video and not args.no_videos:
                src = os.path.join(indir, folder, video)
                if not os.path.exists(src):
                    fail(mpath, "video", f"{src} does not exist")
                ep["video"] = writer.add_video(new_id, src)
            writer.info["tasks"] = [{"id": t} for t in sorted(descriptions)]
            writer.write(ep, mpath)
            sources.append({"id": new_id, "task_id": key[0], "episode_idx": key[1],
                            "source": folder})
        writer.info["tasks"] = task_list(descriptions, path_of)
        writer.info["provenance"] = provenance("pi0", indir, {
            "pool": args.pool, "replan": r, "denoising_step": "last", "episodes": sources})
        writer.finish()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    return writer


# --- our own schema, through numpy ----------------------------------------------------------

def load_dataset(root):
    """Reads a dataset in our schema with json + numpy: (manifest, iterator of episodes)."""
    path = os.path.join(root, "dataset.json")
    try:
        with open(path) as f:
            meta = json.load(f)
    except FileNotFoundError:
        fail(path, "dataset.json", "missing file")
    except json.JSONDecodeError as e:
        fail(path, "dataset.json", f"JSON syntax error: {e}")
    if meta.get("schema_version") != SCHEMA_VERSION:
        fail(path, "schema_version", f"{meta.get('schema_version')!r} (this script reads "
             f"{SCHEMA_VERSION})")

    def episodes():
        for i, ep in enumerate(meta["episodes"]):
            folder = os.path.join(root, ep["dir"])
            out = {k: ep[k] for k in ("id", "task", "seed", "success", "length", "onset_step",
                                      "failure_type")}
            names = ["embeddings", "actions"]
            if ep["has_layers"]:
                names.append("layers")
            if ep["has_samples"]:
                names += ["samples", "inference_steps"]
            if ep["has_tokens"]:
                names += ["token_prob", "token_entropy"]
            for name in names:
                p = os.path.join(folder, name + ".npy")
                if not os.path.exists(p):
                    fail(p, f"episodes[{i}]", "missing file")
                out[name] = np.load(p, allow_pickle=False)
            yield ep, out

    return meta, episodes()


def rewrite(args):
    meta, episodes = load_dataset(args.input)
    writer = DatasetWriter(args.output, {k: meta[k] for k in (
        "suite", "policy", "embed_dim", "action_dim", "control_hz", "tasks", "provenance")})
    try:
        for ep, arrays in episodes:
            if ep["video"]:
                arrays["video"] = writer.add_video(ep["id"], os.path.join(args.input, ep["video"]))
            writer.write(arrays, os.path.join(args.input, ep["dir"]))
        writer.finish()
    except BaseException:
        writer.abort()
        raise
    return writer


# --- command line ---------------------------------------------------------------------------

def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="convert_safe.py", description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="layout", required=True)

    def common(p, policy):
        p.add_argument("input", help="the recorded rollouts")
        p.add_argument("output", help="the dataset folder to create (must be new or empty)")
        p.add_argument("--suite", default="libero10", help="suite name in the manifest")
        p.add_argument("--policy", default=policy, help="policy name in the manifest")
        p.add_argument("--control-hz", type=int, default=20,
                       help="environment steps per second (LIBERO: 20; 0 if unknown)")
        p.add_argument("--no-videos", action="store_true", help="do not copy the videos")

    p = sub.add_parser("openvla", help="OpenVLA on LIBERO: task{id}--ep{idx}--succ{0|1}.pkl/.csv")
    common(p, "openvla")
    p.add_argument("--pool", choices=["mean", "max", "last", "none"], default="mean",
                   help="pooling over the 7 action-token states (none: embeddings are the mean "
                   "and layers.npy keeps all token states as [T, 7, d])")
    p.add_argument("--csv-only", choices=["skip", "error"], default="skip",
                   help="a CSV without its pickle: skip it with a warning, or fail")
    p = sub.add_parser("pi0", help="pi0: IN/<episode>/meta.json + inference_NNNN.npz")
    common(p, "pi0")
    p.add_argument("--pool", choices=["mean", "max", "last", "step"], default="mean",
                   help="per executed step, from the final denoising step's [H, D] states: "
                   "pool over the H chunk rows (mean, max, last), or step: row j for the j-th "
                   "step executed from the chunk")
    p.add_argument("--replan", type=int, default=5, help="steps executed per inference")
    p = sub.add_parser("rewrite", help="read a dataset in our schema with numpy, write it again")
    p.add_argument("input")
    p.add_argument("output")
    args = parser.parse_args(argv)
    try:
        run = {"openvla": convert_openvla, "pi0": convert_pi0, "rewrite": rewrite}[args.layout]
        w = run(args)
        print(f"convert_safe.py: wrote {len(w.episodes)} episodes to {args.output}",
              file=sys.stderr)
        return 0
    except ConvertError as e:
        print(f"convert_safe.py: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"convert_safe.py: error: {e.filename}: {e.strerror}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
