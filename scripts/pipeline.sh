# hudor_run_task TASK OUT SEED EPISODES CONFIGS JOBS [REWARDS]: the whole method on one task, with the apps
# in $build: a simulated human demonstration, the open-loop replay, residual RL with each reward
# (HuDOR, Point-OT, Image-OT; JOBS trainings at a time; the first half of the episodes explore, as
# the reference's 5,000 of 10,000 steps), and the evaluation table over CONFIGS
# object starts. REWARDS (default "hudor point_ot image_ot") are the rewards trained and evaluated
# beside the replay. Writes OUT/TASK/{demo, runs/<reward>/, eval/} and OUT/TASK/eval.jsonl.
# HUDOR_TASKS_DIR, when set, is the folder of task files to use instead of tasks/.
# Sourced by demo.sh and results.sh after hudor_build.
hudor_run_task() {
  local task="$1" out="$2" seed="$3" episodes="$4" configs="$5" jobs="$6" rewards="${7:-hudor point_ot image_ot}"
  local dir="$out/$task" demo="$out/$task/demo"
  local tasks_flag=()
  [ -n "${HUDOR_TASKS_DIR:-}" ] && tasks_flag=(--tasks "$HUDOR_TASKS_DIR")
  if [ -e "$dir" ]; then
    # An earlier run's outputs are kept, renamed aside (never deleted or overwritten).
    local kept="$dir.$(date +%Y%m%d-%H%M%S)" n=1
    while [ -e "$kept" ]; do kept="$dir.$(date +%Y%m%d-%H%M%S).$n"; n=$((n + 1)); done  # two calls in one second
    mv "$dir" "$kept"
    echo "== [$task] the earlier run in $dir is kept as $kept"
  fi
  mkdir -p "$dir/runs"
  echo "== [$task] simulated human demonstration (seed $seed) -> $demo"
  "$build/examples/hudor_make_demo/hudor-make-demo" --task "$task" --seed "$seed" --out "$demo" "${tasks_flag[@]}"
  echo "== [$task] open-loop replay of the retargeted demonstration"
  "$build/examples/hudor_replay/hudor-replay" --demo "$demo" "${tasks_flag[@]}"
  echo "== [$task] residual RL, $episodes episodes per reward ($jobs at a time); logs, checkpoints, plots in $dir/runs/"
  # At most JOBS at a time; each training's own status is collected by its pid (wait -n can miss a
  # job that ended before it was called, and then reported a failure when none had failed).
  local reward pid pids=() failed=0
  for reward in $rewards; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
    "$build/examples/hudor_train/hudor-train" --demo "$demo" --out "$dir/runs/$reward" --reward "$reward" \
      --episodes "$episodes" --explore-episodes "$((episodes / 2))" --seed "$seed" "${tasks_flag[@]}" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do
    wait "$pid" || failed=1
  done
  if [ "$failed" -ne 0 ]; then
    echo "hudor_run_task: a training run of $task failed" >&2
    return 1
  fi
  echo "== [$task] evaluation: $configs object starts per method"
  local methods="replay,${rewards// /,}"
  "$build/examples/hudor_eval/hudor-eval" --demo "$demo" --runs "$dir/runs" --methods "$methods" --configs "$configs" --out "$dir/eval" \
    --json-out "$dir/eval.jsonl" "${tasks_flag[@]}"
}
