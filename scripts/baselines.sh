#!/usr/bin/env bash
# The offline behaviour-cloning baselines of the paper's Table I (issue 29), evaluated on the test
# starts (seeds 5000000.., read by no other step; experiment/start_sets.hpp) like every method of
# scripts/results.sh, nothing chosen on them:
#   - a set of simulated human demonstrations per task (hudor-make-demo at seeds FIRST..FIRST+N-1,
#     default 100..129: no collision with results.sh's demonstration seeds 0-2; each draws its
#     object start over the task's area from its seed);
#   - bc_1: VQ-BeT on demonstration seed 0's demonstration (results.sh's, the reference);
#   - bc_30: VQ-BeT on the N demonstrations, in the frame of the reference;
#   - pointcloud_bc: the same policy with a PointNet over each step's 5,000-point cloud, on the N;
#   - hudor-eval of bc_1, bc_30 and pointcloud_bc on CONFIGS test starts with --demo the reference.
# Writes OUT/<task>/{demos/seed<S>, runs/{bc_1,bc_30,pointcloud_bc}, eval/, eval.jsonl} and
# OUT/baselines.jsonl (the rows, beside results.sh's results.jsonl for Table I). The reference is
# RESULTS/seed0/<task>/demo when results.sh made it, else made here at seed 0 (the same
# demonstration: hudor-make-demo is deterministic, and hudor-eval checks its hash).
#   scripts/baselines.sh [--results DIR] [--first-seed S] [--demos N] [--epochs E] [--pointcloud-epochs E]
#                        [--steps-per-epoch K] [--vqvae-steps V] [--points P] [--configs N] [--jobs J] [--tasks "a b"] [--out DIR]
# HUDOR_BASELINES_CHECK_ONLY=1 checks the arguments and stops before installing, building or running.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
results="$here/../runs/results"
first_seed=100
demos=30
epochs=50
pointcloud_epochs=50
steps_per_epoch=100
vqvae_steps=2000
points=5000
configs=30
jobs=2
tasks="paper_sliding bread_picking card_sliding music_box_opening"
out="$here/../runs/baselines"
while [ $# -gt 0 ]; do
  case "$1" in
    --results) results="${2:?--results needs a folder}"; shift 2 ;;
    --first-seed) first_seed="${2:?--first-seed needs a number}"; shift 2 ;;
    --demos) demos="${2:?--demos needs a number}"; shift 2 ;;
    --epochs) epochs="${2:?--epochs needs a number}"; shift 2 ;;
    --pointcloud-epochs) pointcloud_epochs="${2:?--pointcloud-epochs needs a number}"; shift 2 ;;
    --steps-per-epoch) steps_per_epoch="${2:?--steps-per-epoch needs a number}"; shift 2 ;;
    --vqvae-steps) vqvae_steps="${2:?--vqvae-steps needs a number}"; shift 2 ;;
    --points) points="${2:?--points needs a number}"; shift 2 ;;
    --configs) configs="${2:?--configs needs a number}"; shift 2 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
    --tasks) tasks="${2:?--tasks needs names}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    -h|--help) sed -n '2,/^[^#]/{/^#/p}' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "baselines.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
# Every argument checked before anything is installed, built or run.
for pair in "--demos:$demos" "--epochs:$epochs" "--pointcloud-epochs:$pointcloud_epochs" "--steps-per-epoch:$steps_per_epoch" \
            "--vqvae-steps:$vqvae_steps" "--points:$points" "--configs:$configs" "--jobs:$jobs"; do
  [[ "${pair#*:}" =~ ^[1-9][0-9]*$ ]] || { echo "baselines.sh: ${pair%%:*} '${pair#*:}': not a positive integer" >&2; exit 2; }
done
[[ "$first_seed" =~ ^[0-9]+$ ]] || { echo "baselines.sh: --first-seed '$first_seed' is not a non-negative integer" >&2; exit 2; }
last_seed=$((first_seed + demos - 1))
if [ "$first_seed" -le 2 ]; then
  echo "baselines.sh: --first-seed $first_seed: seeds $first_seed..$last_seed collide with results.sh's demonstration seeds 0-2" >&2; exit 2
fi
[ -n "$tasks" ] || { echo "baselines.sh: --tasks needs at least one task" >&2; exit 2; }
for t in $tasks; do
  case "$t" in
    paper_sliding|bread_picking|card_sliding|music_box_opening) ;;
    *) echo "baselines.sh: task '$t' is not paper_sliding, bread_picking, card_sliding or music_box_opening" >&2; exit 2 ;;
  esac
done
# The transformer stage must have steps: the evaluation refuses a run still in its autoencoder stage.
for pair in "--epochs:$epochs" "--pointcloud-epochs:$pointcloud_epochs"; do
  [ $(( ${pair#*:} * steps_per_epoch )) -gt "$vqvae_steps" ] || {
    echo "baselines.sh: ${pair%%:*} ${pair#*:} x --steps-per-epoch $steps_per_epoch steps do not pass --vqvae-steps $vqvae_steps (the autoencoder's)" >&2; exit 2; }
done
[ -z "${HUDOR_BASELINES_CHECK_ONLY:-}" ] || { echo "baselines.sh: arguments valid"; exit 0; }
source "$here/deps.sh"
source "$here/pipeline.sh"
hudor_begin "$out"
build="${HUDOR_BUILD_DIR:-$here/../build}"
start=$(date +%s)
bc_train() {  # OUT MODEL EPOCHS [hudor-bc-train flags...]
  local run="$1" model="$2" n="$3"
  shift 3
  "$build/examples/hudor_bc_train/hudor-bc-train" --out "$run" --model "$model" --epochs "$n" --steps-per-epoch "$steps_per_epoch" \
    --vqvae-steps "$vqvae_steps" --points "$points" --quiet "${hudor_tasks_flag[@]}" "$@"
}

# 1. The demonstrations (the reference, and the set at seeds FIRST..LAST).
declare -A reference
for task in $tasks; do
  mkdir -p "$out/$task/runs" "$out/$task/demos"
  if [ -d "$results/seed0/$task/demo" ]; then
    reference[$task]="$results/seed0/$task/demo"
  else
    reference[$task]="$out/$task/demo_seed0"
    echo "== [$task] the reference demonstration (seed 0; $results/seed0/$task/demo is missing)"
    hudor_make_demo "$task" "${reference[$task]}" 0 > /dev/null
  fi
  echo "== [$task] $demos simulated human demonstrations, seeds $first_seed..$last_seed"
  for seed in $(seq "$first_seed" "$last_seed"); do
    hudor_make_demo "$task" "$out/$task/demos/seed$seed" "$seed" > /dev/null
  done
done

# 2. The trainings, JOBS at a time.
pids=()
for task in $tasks; do
  dir="$out/$task"
  set_demos=()
  for seed in $(seq "$first_seed" "$last_seed"); do set_demos+=("$dir/demos/seed$seed"); done
  hudor_at_most "$jobs"
  echo "== [$task] training bc_1 (the reference demonstration, $epochs epochs)"
  bc_train "$dir/runs/bc_1" vqbet "$epochs" --demos "${reference[$task]}" > "$dir/runs/bc_1.out" 2>&1 &
  pids+=($!)
  hudor_at_most "$jobs"
  echo "== [$task] training bc_30 ($demos demonstrations, $epochs epochs)"
  bc_train "$dir/runs/bc_30" vqbet "$epochs" --demos "${set_demos[@]}" --reference "${reference[$task]}" > "$dir/runs/bc_30.out" 2>&1 &
  pids+=($!)
  hudor_at_most "$jobs"
  echo "== [$task] training pointcloud_bc ($demos demonstrations, $pointcloud_epochs epochs)"
  bc_train "$dir/runs/pointcloud_bc" pointcloud "$pointcloud_epochs" --demos "${set_demos[@]}" --reference "${reference[$task]}" \
    > "$dir/runs/pointcloud_bc.out" 2>&1 &
  pids+=($!)
done
if ! hudor_wait "${pids[@]}"; then
  echo "baselines.sh: a training run failed (its .out beside it under $out/<task>/runs)" >&2
  exit 1
fi

# 3. The evaluations on the test starts, JOBS at a time.
pids=()
for task in $tasks; do
  dir="$out/$task"
  hudor_at_most "$jobs"
  echo "== [$task] evaluation of bc_1, bc_30 and pointcloud_bc on $configs test starts"
  "$build/examples/hudor_eval/hudor-eval" --demo "${reference[$task]}" --runs "$dir/runs" --methods bc_1,bc_30,pointcloud_bc --configs "$configs" \
    --out "$dir/eval" --json-out "$dir/eval.jsonl" "${hudor_tasks_flag[@]}" > "$dir/eval.out" 2> "$dir/eval.err" &
  pids+=($!)
done
if ! hudor_wait "${pids[@]}"; then
  echo "baselines.sh: an evaluation failed (its .err beside it under $out)" >&2
  exit 1
fi
cat "$out"/*/eval.jsonl > "$out/baselines.jsonl"
echo "== all rows: $out/baselines.jsonl ($(( $(date +%s) - start )) s after the build)"
for task in $tasks; do cat "$out/$task/eval.out"; done
