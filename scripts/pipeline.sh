# The steps of the experiments, with the apps in $build (sourced by demo.sh and results.sh after
# hudor_build). HUDOR_TASKS_DIR, when set, is the folder of task files to use instead of tasks/.
#
# hudor_run_task TASK OUT SEED EPISODES CONFIGS JOBS [REWARDS]: the whole method on one task: a
# simulated human demonstration (seed SEED), the open-loop replay, residual RL with each reward
# (HuDOR, Point-OT, Image-OT; training seed SEED; JOBS trainings at a time; the first half of the
# episodes explore, as the reference's 5,000 of 10,000 steps), and the evaluation table over CONFIGS
# test starts. REWARDS (default "hudor point_ot image_ot") are the rewards trained and evaluated
# beside the replay. Writes OUT/TASK/{demo, runs/<reward>/, eval/} and OUT/TASK/eval.jsonl.

hudor_tasks_flag=()
[ -n "${HUDOR_TASKS_DIR:-}" ] && hudor_tasks_flag=(--tasks "$HUDOR_TASKS_DIR")

# hudor_keep_aside DIR: an earlier run's outputs in DIR are kept, renamed aside (never deleted or overwritten).
hudor_keep_aside() {
  local dir="$1"
  [ -e "$dir" ] || return 0
  local kept="$dir.$(date +%Y%m%d-%H%M%S)" n=1
  while [ -e "$kept" ]; do kept="$dir.$(date +%Y%m%d-%H%M%S).$n"; n=$((n + 1)); done  # two calls in one second
  mv "$dir" "$kept"
  echo "== the earlier run in $dir is kept as $kept"
}

# hudor_begin OUT: installs what is missing, builds, keeps an earlier OUT aside and makes it anew.
hudor_begin() {
  hudor_install_deps
  hudor_build
  hudor_keep_aside "$1"
  mkdir -p "$1"
}

# hudor_make_demo TASK DEMO SEED: the simulated human demonstration of TASK at SEED into DEMO.
hudor_make_demo() {
  "$build/examples/hudor_make_demo/hudor-make-demo" --task "$1" --seed "$3" --out "$2" "${hudor_tasks_flag[@]}"
}

# hudor_train DEMO OUT REWARD EPISODES SEED [FLAGS...]: one training run (half of the episodes explore).
hudor_train() {
  local demo="$1" out="$2" reward="$3" episodes="$4" seed="$5"
  shift 5
  "$build/examples/hudor_train/hudor-train" --demo "$demo" --out "$out" --reward "$reward" \
    --episodes "$episodes" --explore-episodes "$((episodes / 2))" --seed "$seed" --quiet "${hudor_tasks_flag[@]}" "$@"
}

# hudor_wait PIDS...: waits for each job by its pid (wait -n can miss a job that ended before it was
# called, and then reported a failure when none had failed); returns 1 if any failed.
hudor_wait() {
  local pid failed=0
  for pid in "$@"; do wait "$pid" || failed=1; done
  return "$failed"
}

# hudor_at_most JOBS: waits until fewer than JOBS background jobs run.
hudor_at_most() {
  while [ "$(jobs -rp | wc -l)" -ge "$1" ]; do sleep 1; done
}

hudor_run_task() {
  local task="$1" out="$2" seed="$3" episodes="$4" configs="$5" jobs="$6" rewards="${7:-hudor point_ot image_ot}"
  local dir="$out/$task" demo="$out/$task/demo"
  hudor_keep_aside "$dir"
  mkdir -p "$dir/runs"
  echo "== [$task] simulated human demonstration (seed $seed) -> $demo"
  hudor_make_demo "$task" "$demo" "$seed"
  echo "== [$task] open-loop replay of the retargeted demonstration"
  "$build/examples/hudor_replay/hudor-replay" --demo "$demo" "${hudor_tasks_flag[@]}"
  echo "== [$task] residual RL, $episodes episodes per reward ($jobs at a time); logs, checkpoints, plots in $dir/runs/"
  local reward pids=()
  for reward in $rewards; do
    hudor_at_most "$jobs"
    hudor_train "$demo" "$dir/runs/$reward" "$reward" "$episodes" "$seed" &
    pids+=($!)
  done
  if ! hudor_wait "${pids[@]}"; then
    echo "hudor_run_task: a training run of $task failed" >&2
    return 1
  fi
  echo "== [$task] evaluation: $configs test starts per method"
  local methods="replay,${rewards// /,}"
  "$build/examples/hudor_eval/hudor-eval" --demo "$demo" --runs "$dir/runs" --methods "$methods" --configs "$configs" --out "$dir/eval" \
    --json-out "$dir/eval.jsonl" "${hudor_tasks_flag[@]}"
}
