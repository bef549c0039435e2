#!/usr/bin/env python3
"""The checks of scripts/chaos.sh (issue 21; docs/reliability.md).

  chaos_check.py check TREE        nothing published under TREE is partial
  chaos_check.py compare REF TREE  TREE holds the same files with the same bytes as REF

`check` reads every published file (names not starting with .tmp_): JSON parses; an NPY file's
size is its header plus its shape's bytes; a PNG ends with its IEND chunk; an MP4 has its
moov box; an HTML page ends with </html>; a dataset manifest's episodes have their folders,
arrays of the listed length and their listed videos. A file being written right now by a
process that was not killed would fail these checks, so run it on a tree no process writes.

`compare` puts both trees through the same reading. In JSON, the tree's own absolute path is
written as <ROOT>. Files that carry measured time are compared with their timings taken out:
  - JSON keys naming times (seconds, *_us_per_step, *_ms_per_step, date, ...) are dropped,
    and so is every dataset manifest's provenance.
  - The latency table, the closed-loop tables (their monitor latency column), the report page
    and provenance.json are left out.
Unpublished temporaries (.tmp_*) and lock files are counted, not compared. Exit status 1, with
every difference listed, when the trees differ.
"""
import hashlib
import json
import os
import re
import struct
import sys

TIME_KEY = re.compile(r"(^|_)(seconds|second|date|wall|host|us_per_step|ms_per_step|epoch_seconds|machine|cpu)(_|$)")
SKIP_COMPARE = re.compile(
    r"(^|/)(provenance\.json|index\.html|latency\.(md|tex|csv|json)|closed_loop_[^/]*\.(md|tex|csv|json)|\.lock)$")


def unpublished(name):
    return name.startswith(".tmp_") or name.endswith(".tmp")


def walk(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        for f in sorted(filenames):
            full = os.path.join(dirpath, f)
            yield os.path.relpath(full, root), full


def npy_header(path):
    """(data offset, shape, descr) of an NPY file, or None when it is not one"""
    with open(path, "rb") as fh:
        head = fh.read(12)
        if len(head) < 10 or head[:6] != b"\x93NUMPY":
            return None
        if head[6] == 1:
            hlen, start = struct.unpack("<H", head[8:10])[0], 10
        else:
            if len(head) < 12:
                return None
            hlen, start = struct.unpack("<I", head[8:12])[0], 12
        fh.seek(start)
        header = fh.read(hlen).decode("latin1")
    m_shape = re.search(r"'shape':\s*\(([^)]*)\)", header)
    m_descr = re.search(r"'descr':\s*'([^']*)'", header)
    if not m_shape or not m_descr:
        return None
    dims = [int(x) for x in m_shape.group(1).replace(" ", "").split(",") if x]
    return start + hlen, dims, m_descr.group(1)


def npy_problem(path):
    h = npy_header(path)
    if h is None:
        return "not an NPY file, or a header without shape or descr"
    offset, dims, descr = h
    count = 1
    for d in dims:
        count *= d
    want = offset + count * int(re.sub(r"\D", "", descr) or "1")
    have = os.path.getsize(path)
    if have != want:
        return "NPY of shape %s should be %d bytes, is %d" % (dims, want, have)
    return None


def npy_rows(path):
    dims = npy_header(path)[1]
    return dims[0] if dims else 0


def file_problem(rel, path):
    name = os.path.basename(rel)
    size = os.path.getsize(path)
    try:
        if name.endswith(".json"):
            with open(path, encoding="utf-8") as fh:
                json.load(fh)
        elif name.endswith(".npy"):
            return npy_problem(path)
        elif name.endswith(".png"):
            with open(path, "rb") as fh:
                data = fh.read()
            if not data.startswith(b"\x89PNG\r\n\x1a\n") or b"IEND" not in data[-12:]:
                return "truncated PNG"
        elif name.endswith(".mp4"):
            with open(path, "rb") as fh:
                data = fh.read()
            if data[4:8] != b"ftyp" or b"moov" not in data:
                return "MP4 without its moov box"
        elif name.endswith(".html"):
            with open(path, encoding="utf-8") as fh:
                if not fh.read().rstrip().endswith("</html>"):
                    return "HTML page without </html>"
        elif name.endswith((".md", ".tex", ".csv")) and size == 0:
            return "empty table file"
    except (ValueError, UnicodeDecodeError) as e:
        return "unreadable: %s" % e
    return None


def dataset_problems(root, rel, path):
    """A manifest's episodes: folder, arrays of the listed length, listed video."""
    out = []
    with open(path, encoding="utf-8") as fh:
        manifest = json.load(fh)
    if not isinstance(manifest, dict) or "episodes" not in manifest or "suite" not in manifest:
        return out
    base = os.path.dirname(path)
    for e in manifest["episodes"]:
        d = os.path.join(base, e["dir"])
        emb = os.path.join(d, "embeddings.npy")
        if not os.path.isfile(emb):
            out.append("%s: episode %s listed without %s" % (rel, e["id"], os.path.relpath(emb, root)))
            continue
        if npy_problem(emb) is None and npy_rows(emb) != e["length"]:
            out.append("%s: episode %s has %d steps of embeddings, listed %d" % (rel, e["id"], npy_rows(emb), e["length"]))
        if e.get("video") and not os.path.isfile(os.path.join(base, e["video"])):
            out.append("%s: episode %s lists the missing video %s" % (rel, e["id"], e["video"]))
    return out


def check(root):
    problems, temps, files = [], 0, 0
    for rel, path in walk(root):
        if unpublished(os.path.basename(rel)):
            temps += 1
            continue
        files += 1
        p = file_problem(rel, path)
        if p:
            problems.append("%s: %s" % (rel, p))
        elif os.path.basename(rel) == "dataset.json":
            problems += dataset_problems(root, rel, path)
    return problems, temps, files


def without_times(v, root, in_manifest=False):
    """v without its timing keys, the tree's own location written as <ROOT>"""
    if isinstance(v, dict):
        return {k: without_times(x, root) for k, x in v.items()
                if not TIME_KEY.search(k) and not (in_manifest and k == "provenance")}
    if isinstance(v, list):
        return [without_times(x, root) for x in v]
    if isinstance(v, str):
        return v.replace(root, "<ROOT>")
    return v


def digest(rel, path, root):
    if rel.endswith(".json"):
        with open(path, encoding="utf-8") as fh:
            j = json.load(fh)
        manifest = os.path.basename(rel) == "dataset.json"
        return hashlib.sha256(json.dumps(without_times(j, root, manifest), sort_keys=True).encode()).hexdigest()
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def published(root):
    out = {}
    for rel, path in walk(root):
        if unpublished(os.path.basename(rel)) or SKIP_COMPARE.search(rel):
            continue
        out[rel] = path
    return out


def compare(ref, tree):
    a, b = published(ref), published(tree)
    diffs = ["only in %s: %s" % (ref, r) for r in sorted(set(a) - set(b))]
    diffs += ["only in %s: %s" % (tree, r) for r in sorted(set(b) - set(a))]
    same = 0
    for rel in sorted(set(a) & set(b)):
        if digest(rel, a[rel], os.path.abspath(ref)) == digest(rel, b[rel], os.path.abspath(tree)):
            same += 1
        else:
            diffs.append("differs: %s" % rel)
    return diffs, same


def main(argv):
    if len(argv) == 3 and argv[1] == "check":
        problems, temps, files = check(argv[2])
        for p in problems:
            print("partial: " + p)
        print("checked %d published files under %s (%d unpublished temporaries): %s"
              % (files, argv[2], temps, "ok" if not problems else "%d problems" % len(problems)))
        return 1 if problems else 0
    if len(argv) == 4 and argv[1] == "compare":
        diffs, same = compare(argv[2], argv[3])
        for d in diffs:
            print(d)
        print("compared %s with %s: %d files identical, %d differences" % (argv[3], argv[2], same, len(diffs)))
        return 1 if diffs else 0
    sys.stderr.write(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
