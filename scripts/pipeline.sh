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
# Started with its output in a log file, it appends a status line every 10th episode (hudor-train:
# progress); its progress.log has every episode's full line.
hudor_train() {
  local demo="$1" out="$2" reward="$3" episodes="$4" seed="$5"
  shift 5
  "$build/examples/hudor_train/hudor-train" --demo "$demo" --out "$out" --reward "$reward" \
    --episodes "$episodes" --explore-episodes "$((episodes / 2))" --seed "$seed" "${hudor_tasks_flag[@]}" "$@"
}

# The status block of runs side by side (issue 27). hudor_status_add PID LOG registers a run
# started in the background with its output in LOG; while the script waits (hudor_at_most,
# hudor_wait), each running run has one line, its log's last line. On a terminal the block is
# redrawn in place every second; a run that ended leaves its last line above it, once. Elsewhere
# (CI, a pipe, a log) a run's line is appended when it changed, at most every 30 s, and a run's
# last line once when it ended. A run writes whole lines, so no line is ever two runs' text.
# hudor_say prints a line of the script's own below the block (which is then drawn anew under it).
hudor_status_pids=()
hudor_status_logs=()
hudor_status_drawn=0                # lines of the block on the terminal
hudor_status_printed=0              # when lines were last appended (off a terminal)
declare -A hudor_status_shown=()    # log -> its line last appended (off a terminal)
declare -A hudor_status_ended=()    # log -> 1 once its run's last line is out

# hudor_status_add PID LOG: a run in the block.
hudor_status_add() {
  hudor_status_pids+=("$1")
  hudor_status_logs+=("$2")
}

# hudor_status_clear: no runs in the block (after they have been waited for).
hudor_status_clear() {
  hudor_status_pids=()
  hudor_status_logs=()
  hudor_status_drawn=0
}

# hudor_say TEXT...: a line of the script's own.
hudor_say() {
  hudor_status_drawn=0
  echo "$@"
}

# hudor_show_status [final]: draws or appends the block (final: off a terminal, now).
hudor_show_status() {
  [ "${#hudor_status_logs[@]}" -gt 0 ] || return 0
  local i log line now
  now=$(date +%s)
  local terminal=0
  [ -t 1 ] && terminal=1
  if [ "$terminal" = 0 ] && [ "${1:-}" != final ] && [ $((now - hudor_status_printed)) -lt 30 ]; then return 0; fi
  hudor_status_printed=$now
  local cols=1000
  if [ "$terminal" = 1 ]; then
    cols="$(tput cols 2>/dev/null || echo 120)"
    [ "$hudor_status_drawn" -gt 0 ] && printf '\033[%dA' "$hudor_status_drawn"
    printf '\r\033[J'  # the old block erased
  fi
  local running=()
  for i in "${!hudor_status_logs[@]}"; do
    log="${hudor_status_logs[$i]}"
    line="$(tail -n 1 "$log" 2>/dev/null || true)"
    if ! kill -0 "${hudor_status_pids[$i]}" 2>/dev/null; then
      if [ -z "${hudor_status_ended[$log]:-}" ]; then  # ended: its last line, once
        hudor_status_ended[$log]=1
        if [ -n "$line" ] && [ "$line" != "${hudor_status_shown[$log]:-}" ]; then echo "$line"; fi
      fi
    elif [ "$terminal" = 1 ]; then
      running+=("${line:0:$((cols - 1))}")
    elif [ -n "$line" ] && [ "$line" != "${hudor_status_shown[$log]:-}" ]; then
      echo "$line"
      hudor_status_shown[$log]="$line"
    fi
  done
  hudor_status_drawn=0
  if [ "${#running[@]}" -gt 0 ]; then
    printf '%s\n' "${running[@]}"
    hudor_status_drawn=${#running[@]}
  fi
}

# hudor_wait PIDS...: waits for each job by its pid (wait -n can miss a job that ended before it was
# called, and then reported a failure when none had failed), showing the status block while any
# runs; returns 1 if any failed.
hudor_wait() {
  local pid failed=0
  while :; do
    local alive=0
    for pid in "$@"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" = 1 ] || break
    hudor_show_status
    sleep 1
  done
  hudor_show_status final
  for pid in "$@"; do wait "$pid" || failed=1; done
  return "$failed"
}

# hudor_at_most JOBS: waits until fewer than JOBS background jobs run, showing the status block.
hudor_at_most() {
  while [ "$(jobs -rp | wc -l)" -ge "$1" ]; do
    hudor_show_status
    sleep 1
  done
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
  echo "   (one status line per run; each run's output in $dir/runs/<reward>.out, every episode in <reward>/progress.log)"
  local reward pids=()
  hudor_status_clear
  for reward in $rewards; do
    hudor_at_most "$jobs"
    hudor_train "$demo" "$dir/runs/$reward" "$reward" "$episodes" "$seed" > "$dir/runs/$reward.out" 2>&1 &
    pids+=($!)
    hudor_status_add $! "$dir/runs/$reward.out"
  done
  if ! hudor_wait "${pids[@]}"; then
    for reward in $rewards; do
      echo "--- $dir/runs/$reward.out (last lines):" >&2
      tail -n 5 "$dir/runs/$reward.out" >&2 || true
    done
    hudor_status_clear
    echo "hudor_run_task: a training run of $task failed" >&2
    return 1
  fi
  hudor_status_clear
  echo "== [$task] evaluation: $configs test starts per method"
  local methods="replay,${rewards// /,}"
  "$build/examples/hudor_eval/hudor-eval" --demo "$demo" --runs "$dir/runs" --methods "$methods" --configs "$configs" --out "$dir/eval" \
    --json-out "$dir/eval.jsonl" "${hudor_tasks_flag[@]}"
}
