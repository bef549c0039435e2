#!/usr/bin/env python3
"""Compares the tables of two fdbench results folders cell by cell (issue 21: table rows from
another build against the native build's).

    scripts/compare_tables.py A/tables B/tables [--skip latency] [--max-diff X]
    scripts/compare_tables.py --write-reference RUN/results/tables tests/bench/paper_tiny_tables

For every table JSON in A (B must hold the same ones, and no others): the same rows and columns, the same text
in every non-numeric cell, and for every numeric cell |mean_A - mean_B|. Prints, per table, the
cells compared, how many differ, the largest difference and where, and the largest difference
over the cell's own seed-to-seed sd where the cell has one. Exits 1 when a table is missing on either side or
shaped differently, or when --max-diff is given and a difference exceeds it; 2 on bad usage.
Tables of measured time (latency) are skipped by default.

--write-reference SRC DST keeps, of every table in SRC but the measured-time ones (latency and
the closed-loop tables with their monitor latency column), its id and its rows' means and texts
in DST: the tiny preset's reference that the Paper.Tiny test compares its tables with.
"""
import argparse
import json
import math
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"compare_tables.py: {path}: {e}")


def write_reference(src, dst):
    if not os.path.isdir(src):
        sys.exit(f"compare_tables.py: {src} is not a folder")
    names = sorted(n for n in os.listdir(src) if n.endswith(".json") and n != "latency.json"
                   and not n.startswith("closed_loop_"))
    if not names:
        sys.exit(f"compare_tables.py: {src} holds no table JSON")
    os.makedirs(dst, exist_ok=True)
    for old in os.listdir(dst):
        if old.endswith(".json"):
            os.remove(os.path.join(dst, old))
    for name in names:
        t = load(os.path.join(src, name))
        rows = [[{"mean": c.get("mean"), "text": c.get("text")} for c in row] for row in t["rows"]]
        tmp = os.path.join(dst, "." + name + ".tmp")
        with open(tmp, "w") as f:
            json.dump({"id": t["id"], "rows": rows}, f, separators=(",", ":"))
            f.write("\n")
        os.replace(tmp, os.path.join(dst, name))
    print(f"compare_tables.py: {len(names)} tables written to {dst}")


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--write-reference":
        write_reference(sys.argv[2], sys.argv[3])
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--skip", default="latency", help="table ids not compared, comma separated")
    ap.add_argument("--max-diff", type=float, default=None, help="fail when a cell differs by more")
    args = ap.parse_args()
    for d in (args.a, args.b):
        if not os.path.isdir(d):
            sys.exit(f"compare_tables.py: {d} is not a folder")
    skip = set(filter(None, args.skip.split(",")))
    names = sorted(n for n in os.listdir(args.a) if n.endswith(".json") and n[:-5] not in skip)
    if not names:
        sys.exit(f"compare_tables.py: {args.a} holds no table JSON")
    failed = False
    for name in sorted(n for n in os.listdir(args.b) if n.endswith(".json") and n[:-5] not in skip):
        if name not in names:
            print(f"{name[:-5]:34} missing in {args.a}")
            failed = True
    worst = (0.0, "")
    total = differing = 0
    print(f"{'table':34} {'cells':>6} {'differ':>7} {'max |diff|':>11} {'max |diff|/sd':>14}  where")
    for name in names:
        pb = os.path.join(args.b, name)
        if not os.path.exists(pb):
            print(f"{name[:-5]:34} missing in {args.b}")
            failed = True
            continue
        ta, tb = load(os.path.join(args.a, name)), load(pb)
        ra, rb = ta["rows"], tb["rows"]
        if len(ra) != len(rb) or any(len(x) != len(y) for x, y in zip(ra, rb)):
            print(f"{name[:-5]:34} shaped differently: {len(ra)} against {len(rb)} rows")
            failed = True
            continue
        cells = diff = 0
        big, big_at, big_sd = 0.0, "", 0.0
        for i, (x, y) in enumerate(zip(ra, rb)):
            for j, (ca, cb) in enumerate(zip(x, y)):
                ma, mb = ca.get("mean"), cb.get("mean")
                if ma is None or mb is None:
                    if (ma is None) != (mb is None) or (ma is None and ca.get("text") != cb.get("text")):
                        # a number on one side only, or other text: a difference of its own kind
                        diff += 1
                        big_at = big_at or f"row {i} col {j}: {ca.get('text')!r} / {cb.get('text')!r}"
                        if args.max_diff is not None:
                            failed = True
                    continue
                cells += 1
                d = abs(ma - mb)
                if d > 0:
                    diff += 1
                if d > big:
                    big, big_at = d, f"row {i} ({x[0].get('text', '')}) col {j}"
                sd = ca.get("sd")
                if sd and sd > 0 and math.isfinite(sd):
                    big_sd = max(big_sd, d / sd)
        total += cells
        differing += diff
        if big > worst[0]:
            worst = (big, f"{name[:-5]} {big_at}")
        if args.max_diff is not None and big > args.max_diff:
            failed = True
        print(f"{name[:-5]:34} {cells:6d} {diff:7d} {big:11.4g} {big_sd:14.3g}  {big_at if diff else ''}")
    print(f"all: {total} numeric cells, {differing} differ; the largest difference {worst[0]:.4g} ({worst[1] or 'none'})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
