#!/usr/bin/env bash
# Kill tests (issue 21; docs/reliability.md): each job runs once to the end in a reference folder.
# Then it runs again in a chaos folder, where it is SIGKILLed at N random moments, each time
# followed by a rerun in the same folder. After every kill, scripts/chaos_check.py checks that
# nothing published is partial. Once the job has finished in the chaos folder, its outputs must
# be the reference's, byte for byte. Times are left out: latency, provenance and the recorded
# seconds (chaos_check.py says which).
#
#   scripts/chaos.sh [--mode kill|diskfull|vanish] [--build DIR] [--kills N] [--seed S]
#                    [--jobs collect,fit,paper] [--work DIR] [--keep]
#
# Jobs:
#   collect  fdbench collect: openvla stand-in, LIBERO-10 tasks 0-3, 4 episodes each, one video
#            per task, 2 threads (collect-small: task 0, 3 episodes; for ctest).
#   fit      fdbench eval --methods hide-and-seek on collect's reference dataset: one split
#            seed, 40 epochs, a checkpoint after every epoch (--checkpoint-seconds 0.2).
#   paper    fdbench paper --preset tiny, 2 threads, checkpoints every second.
# Kill moments: uniform in (0.05, 1) x T / N after each start, where T is the reference run's
# wall time. This spreads the N kills over the job's work, and any kill may land in a restart's
# set-up. A kill that comes after the run has finished counts as a miss. The script prints how
# many kills landed.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build kills=20 seed=1 jobs=collect,fit,paper work="" keep=0 mode=kill
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --kills) kills=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --mode) mode=$2; shift 2 ;;
    *) echo "chaos.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
case "$build" in /*) bin=$build/fdbench ;; *) bin=$PWD/$build/fdbench ;; esac
[ -x "$bin" ] || { echo "chaos.sh: no $bin (build first)" >&2; exit 2; }
case "$mode" in kill|diskfull|vanish) ;; *) echo "chaos.sh: --mode must be kill, diskfull or vanish, not '$mode'" >&2; exit 2 ;; esac
if [ -z "$work" ]; then work=$(mktemp -d /tmp/fdb_chaos.XXXXXX); fi
mkdir -p "$work"
[ "$keep" = 1 ] || trap 'rm -rf "$work"' EXIT
# a copy of the binary, so that a rebuild during the run cannot change it between runs
fdb=$work/fdbench
cp "$bin" "$fdb"
check="python3 $PWD/scripts/chaos_check.py"
RANDOM=$seed

now() { date +%s.%N; }

# the command line of job $1 writing into folder $2
command_of() {
  case "$1" in
    collect) echo "$fdb collect --suite libero10 --policy openvla --task 0,1,2,3 --episodes 4 --video 1 --video-size 64 --seed 3 --jobs 2 --quiet --out $2/data" ;;
    collect-small) echo "$fdb collect --suite libero10 --policy openvla --task 0 --episodes 3 --video 1 --video-size 64 --seed 3 --jobs 2 --quiet --out $2/data" ;;
    fit) echo "$fdb eval --data $work/collect/ref/data --seen 3 --unseen 1 --methods hide-and-seek --preset quick --epochs 40 --checkpoint-seconds 0.2 --jobs 2 --quiet --out $2/run --results $2/results" ;;
    paper) echo "$fdb paper --preset tiny --jobs 2 --checkpoint-seconds 1 --quiet --out $2/run --results $2/results" ;;
    *) echo "chaos.sh: unknown job '$1' (collect, collect-small, fit, paper)" >&2; return 2 ;;
  esac
}

# Disk full (--mode diskfull): the job's output folder is a tmpfs of 10 % of the reference's
# bytes. The run must fail with an error naming the folder and the space. Nothing it published
# may be partial. Then the tmpfs grows to 50 % and 90 %, where the rerun must fail the same
# way, and then to room enough, where the rerun must finish with the reference's bytes.
diskfull() {
  local job=$1 ref=$work/$1/ref mnt=$work/$1/full
  mkdir -p "$mnt"
  if ! mount -t tmpfs -o size=1m tmpfs "$mnt" 2>/dev/null; then
    echo "chaos.sh: skipped: cannot mount a tmpfs on $mnt (needs root or CAP_SYS_ADMIN)"
    exit 77
  fi
  trap 'umount "'"$mnt"'" 2>/dev/null || true; [ "'"$keep"'" = 1 ] || rm -rf "'"$work"'"' EXIT
  local bytes cases=0
  bytes=$(du -sb "$ref" | cut -f1)
  for pct in 10 50 90; do
    local size=$(((bytes * pct / 100 + 4095) / 4096 * 4096))
    mount -o remount,size=$size "$mnt"
    if $(command_of "$job" "$mnt/out") > "$work/$job/full.log" 2>&1; then
      echo "chaos.sh: $job finished on a filesystem of $size bytes ($pct % of its $bytes)" >&2; exit 1
    fi
    if ! grep -E "$mnt/out.*(No space left on device|not written completely).*bytes" "$work/$job/full.log" > /dev/null; then
      echo "chaos.sh: $job on a full disk ($pct %): no error naming the path and the space:" >&2
      tail -5 "$work/$job/full.log" >&2; exit 1
    fi
    if ! out=$($check check "$mnt/out"); then
      echo "chaos.sh: $job on a full disk ($pct %): partial outputs" >&2; echo "$out" >&2; exit 1
    fi
    cases=$((cases + 1))
    echo "chaos.sh: $job at $pct % of its bytes: $(grep -m1 -oE "[^ ]*: (write failed|the video).*" "$work/$job/full.log" | sed "s|$mnt/out/||" | cut -c1-160)"
  done
  mount -o remount,size=$((bytes * 3 + 16 * 1048576)) "$mnt"
  if ! $(command_of "$job" "$mnt/out") > "$work/$job/full.log" 2>&1; then
    echo "chaos.sh: $job did not finish once space was freed:" >&2; tail -20 "$work/$job/full.log" >&2; exit 1
  fi
  if ! out=$($check compare "$ref" "$mnt/out"); then
    echo "chaos.sh: $job: the outputs after the full disk differ from the reference:" >&2; echo "$out" >&2; exit 1
  fi
  echo "chaos.sh: $job: $cases disk-full cases failed cleanly; once space was freed the rerun gave the reference's bytes ($(echo "$out" | tail -1))"
  umount "$mnt"
}

# Vanished and read-only folders (--mode vanish), after the collect reference:
#   1. fit reads its dataset through a read-only bind mount: it finishes with the reference's
#      bytes (reading needs no write access);
#   2. collect writes into a read-only mount: it fails with an error naming the folder, and
#      nothing is published;
#   3. fit's dataset is deleted at a random moment of the run; so is paper's libero10-pi0-bc
#      dataset (each where --jobs names it). Each run either finishes (what it had read was in memory) or fails with an
#      error naming a path under the deleted folder. It must not crash (a signal) or hang.
vanish() {
  # the mount keeps the dataset's folder name, which names eval's tables and caches
  local ro=$work/vanish/ro/data data=$work/collect/ref/data v=$work/vanish rc
  mkdir -p "$ro" "$v"
  if ! mount --bind "$data" "$ro" 2>/dev/null || ! mount -o remount,ro,bind "$ro" 2>/dev/null; then
    umount "$ro" 2>/dev/null || true
    echo "chaos.sh: skipped: cannot make a read-only bind mount on $ro (needs root or CAP_SYS_ADMIN)"
    exit 77
  fi
  trap 'umount "'"$ro"'" 2>/dev/null || true; [ "'"$keep"'" = 1 ] || rm -rf "'"$work"'"' EXIT
  # 1. a read-only input
  local fitref=$work/fit/ref fitro=$v/fit-ro
  [ -f "$work/fit/T" ] || { mkdir -p "$fitref"; $(command_of fit "$fitref") > "$v/fit-ref.log" 2>&1; }
  $(command_of fit "$fitro" | sed "s|--data [^ ]*|--data $ro|") > "$v/fit-ro.log" 2>&1 ||
    { echo "chaos.sh: fit on a read-only dataset failed:" >&2; tail -5 "$v/fit-ro.log" >&2; exit 1; }
  out=$($check compare "$fitref" "$fitro") || { echo "$out" >&2; exit 1; }
  echo "chaos.sh: fit from a read-only dataset: same bytes as from a writable one ($(echo "$out" | tail -1))"
  # 2. a read-only output
  rc=0
  $(command_of collect-small "$ro/out") > "$v/collect-ro.log" 2>&1 || rc=$?
  if [ "$rc" = 0 ] || [ "$rc" -ge 128 ] || ! grep -q "$ro/out.*Read-only file system" "$v/collect-ro.log"; then
    echo "chaos.sh: collect into a read-only folder: exit $rc, without an error naming it:" >&2; tail -5 "$v/collect-ro.log" >&2; exit 1
  fi
  echo "chaos.sh: collect into a read-only folder: exit $rc, $(grep -m1 -oE "error: .*" "$v/collect-ro.log" | cut -c1-150)"
  umount "$ro"
  # 3. inputs deleted mid-run
  local T
  for job in fit paper; do
    case ",$jobs," in *",$job,"*) ;; *) continue ;; esac
    local copy=$v/$job-input dir=$v/$job
    rm -rf "$copy" "$dir"
    local target cmd
    if [ "$job" = fit ]; then
      cp -a "$data" "$copy"
      target=$copy
      cmd=$(command_of fit "$dir" | sed "s|--data [^ ]*|--data $copy|")
    else
      target=$dir/run/data/libero10-pi0-bc
      cmd=$(command_of paper "$dir")
    fi
    T=$(cat "$work/$job/T")
    local delay
    delay=$(awk -v t="$T" -v r="$RANDOM" 'BEGIN { printf "%.3f", t * (0.1 + 0.8 * r / 32767) }')
    rc=0
    setsid $cmd > "$v/$job-vanish.log" 2>&1 &
    local pid=$!
    sleep "$delay"
    rm -rf "$target"
    wait "$pid" || rc=$?
    if [ "$rc" -ge 124 ]; then
      echo "chaos.sh: $job with its input deleted at $delay s: killed by a signal or timed out (exit $rc)" >&2
      tail -5 "$v/$job-vanish.log" >&2; exit 1
    fi
    if [ "$rc" != 0 ] && ! grep -q "$target" "$v/$job-vanish.log"; then
      echo "chaos.sh: $job with its input deleted at $delay s: exit $rc without naming $target" >&2
      tail -5 "$v/$job-vanish.log" >&2; exit 1
    fi
    if [ "$rc" = 0 ]; then
      echo "chaos.sh: $job with its input deleted at $delay s: finished (what it needed was already read)"
    else
      echo "chaos.sh: $job with its input deleted at $delay s: exit $rc, $(grep -m1 -oE "(error|failed): .*" "$v/$job-vanish.log" | cut -c1-160)"
    fi
  done
}

total_landed=0
for job in ${jobs//,/ }; do
  command_of "$job" /dev/null > /dev/null
  if [ "$job" = fit ] && [ ! -f "$work/collect/ref/data/dataset.json" ]; then
    mkdir -p "$work/collect/ref"
    $(command_of collect "$work/collect/ref") > "$work/collect/ref.log" 2>&1
  fi
  ref=$work/$job/ref chaos=$work/$job/chaos
  rm -rf "$ref" "$chaos"
  mkdir -p "$ref" "$chaos"
  t0=$(now)
  if ! $(command_of "$job" "$ref") > "$work/$job/ref.log" 2>&1; then
    echo "chaos.sh: the reference $job run failed:" >&2; tail -20 "$work/$job/ref.log" >&2; exit 1
  fi
  T=$(awk -v a="$(now)" -v b="$t0" 'BEGIN { print a - b }')
  echo "$T" > "$work/$job/T"
  if [ "$mode" = diskfull ]; then
    diskfull "$job"
    continue
  fi
  if [ "$mode" = vanish ]; then
    continue  # the references only; the cases run below
  fi
  landed=0 missed=0
  for ((i = 1; i <= kills; i++)); do
    delay=$(awk -v t="$T" -v n="$kills" -v r="$RANDOM" 'BEGIN { printf "%.3f", t / n * (0.05 + 0.95 * r / 32767) }')
    setsid $(command_of "$job" "$chaos") >> "$work/$job/chaos.log" 2>&1 &
    pid=$!
    sleep "$delay"
    if kill -0 "$pid" 2>/dev/null; then
      kill -KILL -- "-$pid" 2>/dev/null || true
      landed=$((landed + 1))
    else
      missed=$((missed + 1))
    fi
    wait "$pid" 2>/dev/null || true
    if ! out=$($check check "$chaos"); then
      echo "chaos.sh: $job, kill $i at $(printf %.2f "$delay") s into a run: partial outputs" >&2
      echo "$out" >&2
      exit 1
    fi
  done
  if ! $(command_of "$job" "$chaos") >> "$work/$job/chaos.log" 2>&1; then
    echo "chaos.sh: the final $job run after the kills failed:" >&2; tail -20 "$work/$job/chaos.log" >&2; exit 1
  fi
  $check check "$chaos" > /dev/null
  if ! out=$($check compare "$ref" "$chaos"); then
    echo "chaos.sh: $job: the killed-and-rerun outputs differ from the reference:" >&2
    echo "$out" >&2
    exit 1
  fi
  printf 'chaos.sh: %-7s reference %6.1f s; %d kills landed, %d after the run had finished; no partial output after any; %s\n' \
    "$job" "$T" "$landed" "$missed" "$(echo "$out" | tail -1)"
  total_landed=$((total_landed + landed))
done
if [ "$mode" = vanish ]; then
  vanish
fi
if [ "$mode" = kill ]; then
  echo "chaos.sh: $total_landed kills landed in all (seed $seed); every final output equals its reference"
fi
