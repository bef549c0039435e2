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
# round"). openvla-bc and pi0-bc are the first round's default recipe, which does not succeed
# yet; they are not shipped.
demos_recipe() {
  case "$1" in
    openvla-bc|pi0-bc) echo "fdbench demos --suite libero10 --per-task 25 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    pi05-bc) echo "fdbench demos --suite vlabench --per-task 25 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    pi05-cube-bc) echo "fdbench demos --suite cube --per-task 25 --seed 0 --noise 0.2 --image-size 64 --out DEMOS" ;;
    *) echo "train-policies: unknown policy '$1' (known: openvla-bc, pi0-bc, pi05-bc, pi05-cube-bc)" >&2; return 2 ;;
  esac
}
train_recipe() {
  case "$1" in
    openvla-bc) echo "fdbench train-policy --arch openvla --suite libero10 --demos DEMOS --epochs 20 --batch 64 --width 256 --trunk-layers 4 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi0-bc) echo "fdbench train-policy --arch flow --suite libero10 --demos DEMOS --epochs 20 --batch 64 --width 256 --trunk-layers 4 --horizon 50 --execute-steps 5 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi05-bc) echo "fdbench train-policy --arch flow --suite vlabench --demos DEMOS --epochs 100 --batch 64 --width 256 --trunk-layers 4 --horizon 10 --execute-steps 5 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    pi05-cube-bc) echo "fdbench train-policy --arch flow --suite cube --demos DEMOS --epochs 100 --batch 64 --width 256 --trunk-layers 4 --horizon 10 --execute-steps 5 --lr 0.0003 --weight-decay 0.0001 --warmup 100 --shift 4 --seed 0 --out OUT" ;;
    *) return 2 ;;
  esac
}

# a recorded field of a policy file's JSON header (core/framed.h: magic line, length, header)
recorded() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
with open(sys.argv[1], 'rb') as f:
    if f.readline().strip() != b'FDBENCH-POLICY':
        sys.exit(sys.argv[1] + ': not a policy file')
    n = int(f.readline())
    header = json.loads(f.read(n))
print(header['training'][sys.argv[2]])
EOF
}

# runs a recipe with the placeholders filled in and this run's thread count
run_recipe() {
  local recipe=$1 demos=$2 out=$3
  local args=${recipe#fdbench }
  args=${args//DEMOS/$demos}
  args=${args//OUT/$out}
  # shellcheck disable=SC2086
  "$fdbench" $args --jobs "$jobs" --quiet
}

mkdir -p "$work"
status=0
for name in "${names[@]}"; do
  dr=$(demos_recipe "$name")
  tr=$(train_recipe "$name")
  shipped=assets/policies/$name.policy
  if [ $check = 1 ]; then
    [ -f "$shipped" ] || { echo "train-policies: $shipped is missing" >&2; status=1; continue; }
    for field in demos_command command; do
      want=$([ $field = command ] && echo "$tr" || echo "$dr")
      got=$(recorded "$shipped" $field)
      if [ "$got" != "$want" ]; then
        echo "train-policies: $shipped records $field '$got', its recipe is '$want'" >&2
        status=1
      fi
    done
  fi
  demos="$work/demos-$(echo "$dr" | sha1sum | cut -c1-12)"
  start=$(date +%s)
  run_recipe "$dr" "$demos" "-"
  mid=$(date +%s)
  out="$work/$name.policy"
  rm -f "$out"
  run_recipe "$tr" "$demos" "$out"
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
