#!/usr/bin/env bash
# The result tables of docs/results.md (issue 25), every evaluation on the test starts (seeds
# 5000000.., read by no other step; experiment/start_sets.hpp), every choice made before on dev:
#   - demonstration seed 0: replay, constant, HuDOR, Point-OT, Image-OT on the four tasks, and HuDOR
#     at training seeds 1 and 2 beside training seed 0 (the run-to-run spread);
#   - demonstration seeds 1 and 2: replay, constant and HuDOR;
#   - the held variant hudor_held on the card at demonstration seed 0 (--held-tasks);
#   - seed 0's replay, constant and HuDOR on every new object of tasks/new_objects/ of those tasks
#     (hudor-eval --object, the paper's Fig. 5; rows in new_objects.jsonl).
# HuDOR is the paper's per-step residual; constant is the replay plus the correction with the
# highest HuDOR reward on hudor-gap's grid over dev starts (--gap-starts, its levels per task), its
# grid's episodes reported as its budget. With --hudor-base constant (the default; deviation 21 of
# docs/sim_tasks_gap.md) HuDOR's residual corrects the replay plus that constant (hudor-train
# --base-correction), so the grids run first, and the kept policy is the validated one (every 25
# learning episodes and at the exploring episodes' end, on dev starts 0-29: a learned residual is
# kept only where a paired t test at 95 % puts its rewards above the constant's there, deviation
# 24), and its learner warms the critic up and weighs the residual's magnitude (deviation 22);
# --hudor-base none: the bare replay, the reference's learner and the best window of training
# rewards, as before.
# Point-OT, Image-OT and hudor_held always correct the bare replay (the grid is HuDOR's reward's). Every training run plays ENVS environments at once
# (hudor-train --envs, docs/scaling.md), JOBS runs at a time; each stage says how long it took.
# ENVS is part of a run (it is the same run for its seed and ENVS, on any machine); JOBS is not.
# Then results.jsonl, a table with 95 % Wilson intervals and one figure per task
# (results/<task>_success.png: each method's success rate on the test starts with its interval,
# per demonstration seed). Installs what is missing and builds like demo.sh.
#   scripts/results.sh [--episodes N] [--configs N] [--gap-starts N] [--jobs J] [--envs E] [--tasks "a b"] [--seeds "0 1 2"]
#                      [--training-seeds "1 2"] [--held-tasks "card_sliding"] [--hudor-base constant|none] [--out DIR]
# HUDOR_RESULTS_CHECK_ONLY=1 checks the arguments and stops before installing, building or running.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
episodes=300
configs=30
gap_starts=10
jobs=2
envs=2
tasks="paper_sliding bread_picking card_sliding music_box_opening"
seeds="0 1 2"
training_seeds="1 2"
held_tasks="card_sliding"
hudor_base=constant
# HuDOR's validation with the base: its interval, starts and rule (deviations 21 and 24 of
# docs/sim_tasks_gap.md; the starts and the rule chosen on dev starts 30-199).
hudor_validation=(--validate-every 25 --validate-episodes 30 --validation-rule significant_gain)
# With the base, HuDOR's learner also warms its critic up on the exploring episodes and weighs the
# residual's magnitude in the actor's loss (deviation 22 of docs/sim_tasks_gap.md, chosen on dev).
hudor_learner=(--critic-warmup 5000 --residual-penalty 1)
out="$here/../runs/results"
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes="${2:?--episodes needs a number}"; shift 2 ;;
    --configs) configs="${2:?--configs needs a number}"; shift 2 ;;
    --gap-starts) gap_starts="${2:?--gap-starts needs a number}"; shift 2 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
    --envs) envs="${2:?--envs needs a number}"; shift 2 ;;
    --tasks) tasks="${2:?--tasks needs names}"; shift 2 ;;
    --seeds) seeds="${2:?--seeds needs numbers}"; shift 2 ;;
    --training-seeds) training_seeds="${2-}"; shift 2 ;;
    --held-tasks) held_tasks="${2-}"; shift 2 ;;
    --hudor-base) hudor_base="${2:?--hudor-base needs constant or none}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    -h|--help) sed -n '2,/^[^#]/{/^#/p}' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "results.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
# Every argument checked before anything is installed, built or run.
for pair in "--episodes:$episodes" "--configs:$configs" "--gap-starts:$gap_starts" "--jobs:$jobs" "--envs:$envs"; do
  [[ "${pair#*:}" =~ ^[1-9][0-9]*$ ]] || { echo "results.sh: ${pair%%:*} '${pair#*:}': not a positive integer" >&2; exit 2; }
done
for n in $seeds $training_seeds; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "results.sh: seed '$n' is not a non-negative integer" >&2; exit 2; }
done
[ -n "$seeds" ] || { echo "results.sh: --seeds needs at least one demonstration seed" >&2; exit 2; }
for t in $tasks $held_tasks; do
  case "$t" in
    paper_sliding|bread_picking|card_sliding|music_box_opening) ;;
    *) echo "results.sh: task '$t' is not paper_sliding, bread_picking, card_sliding or music_box_opening" >&2; exit 2 ;;
  esac
done
case "$hudor_base" in
  constant|none) ;;
  *) echo "results.sh: --hudor-base '$hudor_base' is not constant or none" >&2; exit 2 ;;
esac
[ -z "${HUDOR_RESULTS_CHECK_ONLY:-}" ] || { echo "results.sh: arguments valid"; exit 0; }
source "$here/deps.sh"
source "$here/pipeline.sh"
hudor_install_deps
hudor_build
build="${HUDOR_BUILD_DIR:-$here/../build}"
hudor_keep_aside "$out"
mkdir -p "$out"
start=$(date +%s)
stage_start=$start
# stage_took NAME: how long the stage just ended took (and the next one starts now).
stage_took() {
  local now
  now=$(date +%s)
  echo "== $1 took $(( now - stage_start )) s"
  stage_start=$now
}
# The grid's levels per explored axis: 5 on the tasks that explore x and z, 3 on the music box (x, y, z).
levels_of() { [ "$1" = music_box_opening ] && echo 3 || echo 5; }

# 1. The demonstrations.
for seed in $seeds; do
  for task in $tasks; do
    mkdir -p "$out/seed$seed/$task/runs/constant"
    echo "== [$task, demonstration seed $seed] simulated human demonstration"
    hudor_make_demo "$task" "$out/seed$seed/$task/demo" "$seed"
  done
done

# 2. The constant correction's grids (dev starts), JOBS at a time: before the training runs, which
# start from them with --hudor-base constant.
pids=()
for seed in $seeds; do
  for task in $tasks; do
    dir="$out/seed$seed/$task"
    hudor_at_most "$jobs"
    hudor_say "== [$task, demonstration seed $seed] hudor-gap on $gap_starts dev starts -> $dir/runs/constant/gap.json"
    "$build/examples/hudor_gap/hudor-gap" --demo "$dir/demo" --levels "$(levels_of "$task")" --starts "$gap_starts" \
      --out "$dir/runs/constant/gap.json" "${hudor_tasks_flag[@]}" > "$dir/runs/constant/gap.out" 2> "$dir/runs/constant/gap.err" &
    pids+=($!)
  done
done
if ! hudor_wait "${pids[@]}"; then
  echo "results.sh: a grid failed (its gap.err under $out/seed*/*/runs/constant)" >&2
  exit 1
fi
stage_took "the demonstrations and the constant's grids"

# 3. The training runs, JOBS at a time.
pids=()
for seed in $seeds; do
  for task in $tasks; do
    dir="$out/seed$seed/$task"
    base=()
    [ "$hudor_base" = constant ] && base=(--base-correction "$dir/runs/constant/gap.json" "${hudor_validation[@]}" "${hudor_learner[@]}")
    rewards="hudor"
    [ "$seed" = 0 ] && rewards="hudor point_ot image_ot"
    for reward in $rewards; do
      hudor_at_most "$jobs"
      flags=(--envs "$envs")
      [ "$reward" = hudor ] && flags+=("${base[@]}")
      hudor_say "== [$task, demonstration seed $seed] training $reward (training seed 0, $episodes episodes, $envs environments)"
      hudor_train "$dir/demo" "$dir/runs/$reward" "$reward" "$episodes" 0 "${flags[@]}" > "$dir/runs/$reward.out" 2>&1 &
      pids+=($!)
      hudor_status_add $! "$dir/runs/$reward.out"
    done
    if [ "$seed" = 0 ]; then
      for training_seed in $training_seeds; do
        hudor_at_most "$jobs"
        hudor_say "== [$task, demonstration seed 0] training hudor at training seed $training_seed"
        mkdir -p "$dir/runs_training_seed$training_seed"
        hudor_train "$dir/demo" "$dir/runs_training_seed$training_seed/hudor" hudor "$episodes" "$training_seed" --envs "$envs" "${base[@]}" \
          > "$dir/runs_training_seed$training_seed/hudor.out" 2>&1 &
        pids+=($!)
        hudor_status_add $! "$dir/runs_training_seed$training_seed/hudor.out"
      done
      if [[ " $held_tasks " == *" $task "* ]]; then
        hudor_at_most "$jobs"
        hudor_say "== [$task, demonstration seed 0] training hudor_held (the held variant)"
        hudor_train "$dir/demo" "$dir/runs/hudor_held" hudor "$episodes" 0 --policy held --envs "$envs" > "$dir/runs/hudor_held.out" 2>&1 &
        pids+=($!)
        hudor_status_add $! "$dir/runs/hudor_held.out"
      fi
    fi
  done
done
if ! hudor_wait "${pids[@]}"; then
  hudor_status_clear
  echo "results.sh: a training run failed (its .out beside it under $out)" >&2
  exit 1
fi
hudor_status_clear
stage_took "the training runs"

# 4. The evaluations on the test starts, JOBS at a time.
pids=()
for seed in $seeds; do
  for task in $tasks; do
    dir="$out/seed$seed/$task"
    methods="replay,constant,hudor"
    [ "$seed" = 0 ] && methods="replay,constant,hudor,point_ot,image_ot"
    [ "$seed" = 0 ] && [[ " $held_tasks " == *" $task "* ]] && methods="$methods,hudor_held"
    hudor_at_most "$jobs"
    echo "== [$task, demonstration seed $seed] evaluation of $methods on $configs test starts"
    "$build/examples/hudor_eval/hudor-eval" --demo "$dir/demo" --runs "$dir/runs" --methods "$methods" --configs "$configs" \
      --out "$dir/eval" --json-out "$dir/eval.jsonl" "${hudor_tasks_flag[@]}" > "$dir/eval.out" 2> "$dir/eval.err" &
    pids+=($!)
    if [ "$seed" = 0 ]; then
      for training_seed in $training_seeds; do
        hudor_at_most "$jobs"
        "$build/examples/hudor_eval/hudor-eval" --demo "$dir/demo" --runs "$dir/runs_training_seed$training_seed" --methods hudor \
          --configs "$configs" --out "$dir/eval_training_seed$training_seed" --json-out "$dir/eval_training_seed$training_seed.jsonl" \
          "${hudor_tasks_flag[@]}" > "$dir/eval_training_seed$training_seed.out" 2> "$dir/eval_training_seed$training_seed.err" &
        pids+=($!)
      done
    fi
  done
done
if ! hudor_wait "${pids[@]}"; then
  echo "results.sh: an evaluation failed (its .err beside it under $out)" >&2
  exit 1
fi
stage_took "the evaluations on the test starts"

# 5. New objects (the paper's Fig. 5): seed 0's policies, not retrained, on each new object of
# tasks/new_objects/ (its scene, mask and success; the human video the task's own) on the test starts.
objects_dir="${HUDOR_TASKS_DIR:-$here/../tasks}/new_objects"
: > "$out/new_objects.jsonl"
if [[ " $seeds " == *" 0 "* ]] && [ -d "$objects_dir" ]; then
  pids=()
  for file in "$objects_dir"/*.json; do
    [ -e "$file" ] || continue
    name="$(basename "$file" .json)"
    task=""
    for t in $tasks; do [[ "$name" == "$t"_* ]] && task="$t"; done
    [ -n "$task" ] || continue
    dir="$out/seed0/$task"
    hudor_at_most "$jobs"
    echo "== [$task, demonstration seed 0] new object ${name#"$task"_}: replay, constant, hudor on $configs test starts"
    "$build/examples/hudor_eval/hudor-eval" --demo "$dir/demo" --runs "$dir/runs" --methods replay,constant,hudor --object "$file" \
      --configs "$configs" --out "$dir/object_$name" --json-out "$dir/object_$name.jsonl" "${hudor_tasks_flag[@]}" \
      > "$dir/object_$name.out" 2> "$dir/object_$name.err" &
    pids+=($!)
  done
  if ! hudor_wait "${pids[@]}"; then
    echo "results.sh: a new object's evaluation failed (its .err beside it under $out)" >&2
    exit 1
  fi
  find "$out/seed0" -name "object_*.jsonl" -exec cat {} + > "$out/new_objects.jsonl"
  stage_took "the new objects' evaluations"
fi

cat "$out"/seed*/*/eval*.jsonl > "$out/results.jsonl"
echo "== all rows: $out/results.jsonl ($(( $(date +%s) - start )) s after the build)"
/usr/bin/env python3 "$here/results_figures.py" "$out/results.jsonl" "$out/figures"
