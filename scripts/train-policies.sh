#!/usr/bin/env bash
# Trains the shipped learned policies (assets/policies/<name>.policy) from their recipes below,
# or, with --check, retrains them into a scratch folder and checks that every file comes out
# byte for byte as shipped and that each file's recorded commands are its recipe.
#
#   scripts/train-policies.sh [--check] [--jobs J] [--work DIR] [NAME ...]
#
# NAME: openvla-bc, pi0-bc, pi05-bc, pi05-cube-bc (default: all four). The demonstrations are made once per
# recipe in DIR (default build/train-policies) and reused; a killed run resumes (fdbench demos
# skips complete demonstrations, train-policy resumes from its checkpoint with the same bits).
# Times on the 2-core development machine are in docs/learned-policies.md.
set -euo pipefail
cd "$(dirname "$0")/.."

fdbench=${FDBENCH:-build/fdbench}
jobs=2
work=build/train-policies
check=0
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    --check) check=1 ;;
    --jobs) jobs=$2; shift ;;
    --work) work=$2; shift ;;
    -h|--help) sed -n 2,11p "$0"; exit 0 ;;
    -*) echo "train-policies: unknown option $1" >&2; exit 2 ;;
    *) names+=("$1") ;;
  esac
  shift
done
[ ${#names[@]} -gt 0 ] || names=(openvla-bc pi0-bc pi05-bc pi05-cube-bc)
[ -x "$fdbench" ] || { echo "train-policies: $fdbench is not built (cmake --build build)" >&2; exit 2; }

# The recipes, in the canonical form fdbench train-policy records (DEMOS and OUT are
# placeholders for the folders). Why these knobs: docs/learned-policies.md ("First training
# round" and after). openvla-bc: 50 demonstrations per task and 40 epochs ("Fourth round"),
# then the second stage below; pi0-bc: the same 50 demonstrations per task, the tokens velocity
# network and 40 epochs ("Fifth round"), then the second stage; pi05-bc: 100 demonstrations per task rendered without multisampling, the
# tokens velocity network and 30 epochs ("Seventh round"). pi05-cube-bc is not shipped.
demos_recipe() {
  case "$1" in
    openvla-bc) echo "fdbench demos --suite libero10 --per-task 50 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    pi0-bc) echo "fdbench demos --suite libero10 --per-task 50 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    pi05-bc) echo "fdbench demos --suite vlabench --per-task 100 --seed 0 --noise 0.2 --image-size 64 --image-samples 0 --out DEMOS" ;;
    pi05-cube-bc) echo "fdbench demos --suite cube --per-task 25 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    *) echo "train-policies: unknown policy '$1' (known: openvla-bc, pi0-bc, pi05-bc, pi05-cube-bc)" >&2; return 2 ;;
  esac
}
train_recipe() {
  case "$1" in
    openvla-bc) echo "fdbench train-policy --arch openvla --suite libero10 --demos DEMOS --epochs 40 --batch 64 --width 256 --trunk-layers 4 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi0-bc) echo "fdbench train-policy --arch flow --suite libero10 --demos DEMOS --epochs 40 --batch 64 --width 256 --trunk-layers 4 --horizon 50 --execute-steps 5 --flow-net tokens --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi05-bc) echo "fdbench train-policy --arch flow --suite vlabench --demos DEMOS --epochs 30 --batch 64 --width 256 --trunk-layers 4 --horizon 10 --execute-steps 5 --flow-net tokens --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi05-cube-bc) echo "fdbench train-policy --arch flow --suite cube --demos DEMOS --epochs 100 --batch 64 --width 256 --trunk-layers 4 --horizon 10 --execute-steps 5 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    *) return 2 ;;
  esac
}

# A second stage, for the policies that have one: the first round (INIT) fine-tuned. Its second
# folder of demonstrations comes from second_demos_recipe: hand-off demonstrations driven by the
# first round's weights (a DAgger round, docs/learned-policies.md "Hand-off demonstrations": the
# recipe names HANDOFF, writes DEMOS2 and is fine-tuned on with the first folder, --demos DEMOS
# --more-demos DEMOS2), or the first folder's starts made another way and fine-tuned on alone
# (tune_on says "second": the recipe writes DEMOS, which is the fine-tune's only folder).
# openvla-bc and pi0-bc: their first rounds saw MuJoCo's 4x multisampled images, and 4 epochs
# at a third of the learning rate move them onto the same demonstrations rendered without
# multisampling, which render 2.8x faster ("Cameras without multisampling on LIBERO-10").
# Empty for the others.
second_demos_recipe() {
  case "$1" in
    openvla-bc|pi0-bc) echo "fdbench demos --suite libero10 --per-task 50 --seed 0 --noise 0.2 --image-size 64 --image-samples 0 --out DEMOS" ;;
    *) echo "" ;;
  esac
}
tune_recipe() {
  case "$1" in
    openvla-bc) echo "fdbench train-policy --arch openvla --suite libero10 --demos DEMOS --epochs 4 --batch 64 --width 256 --trunk-layers 4 --lr 0.0001 --weight-decay 0.0001 --warmup 100 --shift 4 --init INIT --seed 0 --out OUT" ;;
    pi0-bc) echo "fdbench train-policy --arch flow --suite libero10 --demos DEMOS --epochs 4 --batch 64 --width 256 --trunk-layers 4 --horizon 50 --execute-steps 5 --flow-net tokens --lr 0.0001 --weight-decay 0.0001 --warmup 100 --shift 4 --init INIT --seed 0 --out OUT" ;;
    *) echo "" ;;
  esac
}
tune_on() {
  case "$1" in
    openvla-bc|pi0-bc) echo second ;;
    *) echo both ;;
  esac
}

# a recorded field of a policy file's JSON header (core/framed.h: magic line, length, header);
# a path like init.command or more_demos_commands.0 reads nested fields
recorded() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
with open(sys.argv[1], 'rb') as f:
    if f.readline().strip() != b'FDBENCH-POLICY':
        sys.exit(sys.argv[1] + ': not a policy file')
    n = int(f.readline())
    header = json.loads(f.read(n))
v = header['training']
for k in sys.argv[2].split('.'):
    v = v[int(k)] if isinstance(v, list) else v[k]
print(v)
EOF
}

# runs a recipe with the placeholders filled in and this run's thread count
run_recipe() {
  local recipe=$1 demos=$2 out=$3 demos2=${4:-} init=${5:-}
  local args=${recipe#fdbench }
  args=${args//DEMOS2/$demos2}
  args=${args//DEMOS/$demos}
  args=${args//HANDOFF/$init}
  args=${args//INIT/$init}
  args=${args//OUT/$out}
  # shellcheck disable=SC2086
  "$fdbench" $args --jobs "$jobs" --quiet
}

mkdir -p "$work"
status=0
for name in "${names[@]}"; do
  dr=$(demos_recipe "$name")
  tr=$(train_recipe "$name")
  hr=$(second_demos_recipe "$name")
  ur=$(tune_recipe "$name")
  on=$(tune_on "$name")
  shipped=assets/policies/$name.policy
  if [ $check = 1 ]; then
    [ -f "$shipped" ] || { echo "train-policies: $shipped is missing" >&2; status=1; continue; }
    if [ -z "$ur" ]; then
      fields=("demos_command:$dr" "command:$tr")
    elif [ "$on" = second ]; then
      fields=("demos_command:$hr" "command:$ur" "init.command:$tr" "init.demos_command:$dr")
    else
      fields=("demos_command:$dr" "command:$ur" "more_demos_commands.0:$hr" "init.command:$tr" "init.demos_command:$dr")
    fi
    while IFS= read -r pair; do
      field=${pair%%:*}
      want=${pair#*:}
      got=$(recorded "$shipped" "$field")
      if [ "$got" != "$want" ]; then
        echo "train-policies: $shipped records $field '$got', its recipe is '$want'" >&2
        status=1
      fi
    done < <(printf '%s\n' "${fields[@]}")
  fi
  demos="$work/demos-$(echo "$dr" | sha1sum | cut -c1-12)"
  start=$(date +%s)
  run_recipe "$dr" "$demos" "-"
  mid=$(date +%s)
  out="$work/$name.policy"
  rm -f "$out"
  if [ -n "$ur" ]; then
    # the first round, its hand-off demonstrations (named by that round's bytes), the fine-tune
    round1="$work/$name.round1.policy"
    rm -f "$round1"
    run_recipe "$tr" "$demos" "$round1"
    if [ "$on" = second ]; then
      demos2="$work/demos-$(echo "$hr" | sha1sum | cut -c1-12)"
      run_recipe "$hr" "$demos2" "-"
      run_recipe "$ur" "$demos2" "$out" "" "$round1"
    else
      demos2="$work/handoff-$( (echo "$hr"; sha1sum < "$round1") | sha1sum | cut -c1-12)"
      run_recipe "$hr" "$demos" "-" "$demos2" "$round1"
      run_recipe "$ur" "$demos" "$out" "$demos2" "$round1"
    fi
  else
    run_recipe "$tr" "$demos" "$out"
  fi
  end=$(date +%s)
  echo "train-policies: $name: demonstrations $((mid - start)) s, training $((end - mid)) s ($out)"
  if [ $check = 1 ]; then
    if cmp -s "$out" "$shipped"; then
      echo "train-policies: $name: byte-identical to $shipped"
    else
      echo "train-policies: $name: $out differs from $shipped" >&2
      status=1
    fi
  else
    mkdir -p assets/policies
    cp "$out" "$shipped.tmp" && mv "$shipped.tmp" "$shipped"
    echo "train-policies: $name: wrote $shipped ($(stat -c %s "$shipped") bytes)"
  fi
done
exit $status
