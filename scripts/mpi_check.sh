#!/usr/bin/env bash
# The MPI pipeline against one process (issue 20; docs/cluster.md). Default (ctest mpi.small):
#   1. `fdbench collect` of 2 tasks x 3 episodes with videos and layers, in one process and by
#      `mpirun -n 2`: the same files and bytes (manifest provenance apart);
#   2. `fdbench closed-loop` with takeover on 2 episodes, its detector fitted on --train-data DIR
#      (ctest: the libero10-openvla-bc dataset of the tiny paper run that Paper.Tiny keeps; without
#      it, a 4-task collection made here), in one process and with its episodes over 2 ranks: the
#      same episodes, records and videos (timings apart).
#   The paper pipeline's work items on 2 ranks (`fdbench eval` runs the same pipeline), a failing
#   item and the resume are mpi.paper's (--paper-against).
# --paper: `fdbench paper --preset tiny`, one process with --jobs 2 against mpirun -n 2 with
#   --jobs 1 each, timed; every dataset array, score export, table and figure compared.
# --paper-against DIR (ctest mpi.paper): only the 2-rank run, against the one-process tiny run
#   that the Paper.Tiny test kept in DIR (DIR/run, DIR/results), starting from its learned
#   policies' datasets (collecting the rest). The 2-rank run first fails on
#   purpose at one Hide-and-Seek fit (FDB_FAULT_ITEM): the error names the item and its rank
#   and no table is published; the rerun resumes and must give DIR's bytes.
# Exits 77 (ctest: skipped) when there is no mpirun or fdbench was built without MPI.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$here/../build"
mode=small
work=""
train=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --train-data) train="$2"; shift 2 ;;
    --paper) mode=paper; shift ;;
    --paper-against) mode=against; against="$2"; shift 2 ;;
    *) echo "mpi_check.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
fdb="$build/fdbench"
if ! command -v mpirun > /dev/null; then echo "mpi_check.sh: skipped: no mpirun (apt install openmpi-bin)"; exit 77; fi
if ! "$fdb" --version | grep -q '^MPI: .*mpirun'; then echo "mpi_check.sh: skipped: $fdb was built without MPI"; exit 77; fi
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
# OpenMPI does not free what it (and the components it loads) allocates by MPI_Finalize, so in a
# sanitizer build (FDB_SANITIZE) the ranks run without LeakSanitizer; every one-process run
# here keeps it, and AddressSanitizer's other checks stay on in the ranks (no effect otherwise)
mpi=(env "LSAN_OPTIONS=${LSAN_OPTIONS:+$LSAN_OPTIONS:}detect_leaks=0" mpirun -n 2 --oversubscribe)
if [ -z "$work" ]; then work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT; else mkdir -p "$work"; fi
compare() { /usr/bin/python3 "$here/chaos_check.py" compare "$1" "$2"; }

if [ "$mode" = paper ]; then
  /usr/bin/time -f "%e" -o "$work/one.time" "$fdb" paper --preset tiny --out "$work/one" --jobs 2 --quiet > "$work/one.log" 2>&1
  /usr/bin/time -f "%e" -o "$work/two.time" "${mpi[@]}" "$fdb" paper --preset tiny --out "$work/two" --jobs 1 --quiet > "$work/two.log" 2>&1
  echo "paper --preset tiny: one process --jobs 2 $(cat "$work/one.time") s; mpirun -n 2, --jobs 1 each: $(cat "$work/two.time") s"
  compare "$work/one" "$work/two"
  exit
fi

if [ "$mode" = against ]; then
  test -d "$against/run" && test -d "$against/results" || { echo "mpi_check.sh: $against holds no tiny paper run (run/, results/)"; exit 1; }
  two=(paper --preset tiny --out "$work/two/run" --results "$work/two/results" --jobs 1 --quiet)
  # the learned policies' rollouts (three quarters of the tiny run's collection time: every
  # step renders their cameras) are the one-process run's, copied; the xArm datasets are
  # collected on the 2 ranks, and mpi.small compares a 2-rank collection byte for byte
  mkdir -p "$work/two/run/data"
  for d in "$against"/run/data/*-bc; do cp -r "$d" "$work/two/run/data/"; done
  if FDB_FAULT_ITEM="Hide-and-Seek (ours) (hide-and-seek, split seed 0" "${mpi[@]}" "$fdb" "${two[@]}" > "$work/fault.log" 2>&1; then
    echo "mpi_check.sh: the 2-rank paper run with a failing item succeeded"; exit 1
  fi
  grep -q "error: work item .*Hide-and-Seek (ours) (hide-and-seek, split seed 0.* failed on rank [01]: fault injected" "$work/fault.log" ||
    { echo "mpi_check.sh: the failure does not name the item and its rank:"; tail -20 "$work/fault.log"; exit 1; }
  test ! -e "$work/two/results/tables" || { echo "mpi_check.sh: the failed paper run published tables"; exit 1; }
  /usr/bin/time -f "%e" -o "$work/two.time" "${mpi[@]}" "$fdb" "${two[@]}" > "$work/two.log" 2>&1 || { tail -40 "$work/two.log"; exit 1; }
  echo "paper --preset tiny on mpirun -n 2 (--jobs 1 each), resumed after the failed item: $(cat "$work/two.time") s"
  compare "$against" "$work/two"
  echo "mpi_check.sh: the tiny paper on 2 ranks gives the one-process run's bytes; a failing item names itself and its rank"
  exit
fi

collect=(collect --suite libero10 --policy openvla --task 0,1 --episodes 3 --seed 3 --video 1 --layers --quiet)
"$fdb" "${collect[@]}" --out "$work/one" > /dev/null
"${mpi[@]}" "$fdb" "${collect[@]}" --out "$work/two" > "$work/collect.log" 2>&1 || { cat "$work/collect.log"; exit 1; }
compare "$work/one" "$work/two"
test ! -e "$work/two.shards" || { echo "mpi_check.sh: the shard folders were left behind"; exit 1; }

if [ -z "$train" ]; then
  train="$work/train"
  "$fdb" collect --suite libero10 --policy openvla --task 0,1,2,3 --episodes 4 --seed 4 --quiet --out "$train" > /dev/null
fi
test -f "$train/dataset.json" || { echo "mpi_check.sh: --train-data $train holds no dataset"; exit 1; }
# the protocol's split covers every task of the training data: all seen but one
seen=$(($(/usr/bin/python3 -c 'import json, sys; print(len({e["task"] for e in json.load(open(sys.argv[1]))["episodes"]}))' "$train/dataset.json") - 1))
# the closed loop runs the policy that made the training data (ctest: openvla-bc, the paper's
# default learned stand-in; the 4-task collection above: openvla)
policy=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["policy"])' "$train/dataset.json")
closed=(closed-loop --suite libero10 --policy "$policy" --task 0,1 --episodes-per-task 1 --seed 5 --train-data "$train"
        --seen "$seen" --unseen 1 --epochs 2 --on-alarm takeover --takeover-steps 100 --video 1 --video-size 64 --quiet)
"$fdb" "${closed[@]}" --out "$work/c1" > /dev/null
"${mpi[@]}" "$fdb" "${closed[@]}" --out "$work/c2" > "$work/closed.log" 2>&1 || { cat "$work/closed.log"; exit 1; }
/usr/bin/python3 - "$work/c1" "$work/c2" <<'EOF'
import json, os, sys
a, b = sys.argv[1], sys.argv[2]
ja, jb = (json.load(open(os.path.join(d, "closed_loop.json"))) for d in (a, b))
assert ja["episodes"] == jb["episodes"], "closed-loop episodes differ between one process and 2 ranks"
timing = {"monitor_seconds", "monitor_steps", "policy_seconds", "steps", "seconds", "key"}  # the key hashes the folder's path
for name in sorted(os.listdir(os.path.join(a, "episodes"))):
    ra, rb = (json.load(open(os.path.join(d, "episodes", name))) for d in (a, b))
    assert {k: v for k, v in ra.items() if k not in timing} == {k: v for k, v in rb.items() if k not in timing}, name
for e in ja["episodes"]:
    if e["video"]:
        va, vb = (open(os.path.join(d, e["video"]), "rb").read() for d in (a, b))
        assert va == vb, e["video"] + " differs"
print("closed-loop: %d episodes, their records and videos identical on 2 ranks" % len(ja["episodes"]))
EOF
echo "mpi_check.sh: collect and closed-loop on 2 ranks give the one-process bytes"
