#!/usr/bin/env bash
# The main job: HuDOR on one task (default: paper sliding) from its simulated human demonstration.
# Installs what is missing, builds in build/ (reused on a second run), then:
#   1. a simulated human demonstration of the task (MuJoCo, the project's demonstration format);
#   2. its open-loop replay on the JACO + Allegro (calibration, 5 Hz alignment, arm + hand IK,
#      every command through the safety layer) with the task's success measure;
#   3. online residual RL with the HuDOR object-motion reward and the Point-OT and Image-OT
#      baselines, two at a time (one status line per run, redrawn in place on a terminal; each
#      run's output in runs/<reward>.out, every episode in runs/<reward>/progress.log; CSV logs,
#      checkpoints and PNG plots per run);
#   4. the evaluation table over 10 object starts: replay, HuDOR, Point-OT, Image-OT.
# About 8 minutes on 2 cores after the build with the defaults (300 episodes a run, 150 exploring).
#   scripts/demo.sh [--task NAME] [--seed S] [--episodes N] [--configs N] [--jobs J] [--out DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
task=paper_sliding
seed=0
episodes=300
configs=10
jobs=2
out="$here/../runs/demo"
while [ $# -gt 0 ]; do
  case "$1" in
    --task) task="${2:?--task needs a name}"; shift 2 ;;
    --seed) seed="${2:?--seed needs a number}"; shift 2 ;;
    --episodes) episodes="${2:?--episodes needs a number}"; shift 2 ;;
    --configs) configs="${2:?--configs needs a number}"; shift 2 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    -h|--help) sed -n 2,13p "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
source "$here/deps.sh"
source "$here/pipeline.sh"
hudor_install_deps
hudor_build
build="${HUDOR_BUILD_DIR:-$here/../build}"
mkdir -p "$out"
hudor_run_task "$task" "$out" "$seed" "$episodes" "$configs" "$jobs"
echo "== plots: $out/$task/runs/{hudor,point_ot,image_ot}/{reward,measure,trajectory}.png"
echo "== logs: $out/$task/runs/*/train_log.csv; evaluation: $out/$task/eval/eval.csv (per step: eval/steps.csv), $out/$task/eval.jsonl"
