#!/usr/bin/env bash
# The main job. Installs what is missing, builds in build/ (reused on a second run) and runs the
# most complete pipeline the library has today, on one task (default: paper sliding):
#   1. the JACO + Allegro fingertip kinematics at the home pose, and the time per FK call;
#   2. a simulated human demonstration of the task (MuJoCo), in the demonstration format;
#   3. retargeting: calibration, 5 Hz alignment and arm + hand IK to a joint trajectory;
#   4. open-loop replay of that trajectory in the simulator, through the safety layer,
#      with the task's success measure.
# The residual RL training and the evaluation table (issue 6) are not in this pipeline yet.
#   scripts/demo.sh [--task NAME] [--seed S] [--out DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
task=paper_sliding
seed=0
out="$here/../runs/demo"
while [ $# -gt 0 ]; do
  case "$1" in
    --task) task="${2:?--task needs a name}"; shift 2 ;;
    --seed) seed="${2:?--seed needs a number}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    -h|--help) sed -n 2,11p "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
source "$here/deps.sh"
hudor_install_deps
hudor_build
build="${HUDOR_BUILD_DIR:-$here/../build}"
demo="$out/$task"
mkdir -p "$out"

echo "== 1/4 kinematics"
"$build/examples/fk_demo/hudor-fk-demo" 200000
echo "== 2/4 simulated human demonstration of $task (seed $seed) -> $demo"
"$build/examples/hudor_make_demo/hudor-make-demo" --task "$task" --seed "$seed" --out "$demo"
echo "== 3/4 retargeting to the JACO + Allegro"
"$build/examples/hudor_retarget/hudor-retarget" --demo "$demo" --calibration "$demo/calibration.json" \
  --out "$demo/joint_trajectory.csv"
echo "== 4/4 open-loop replay in the simulator"
"$build/examples/hudor_replay/hudor-replay" --demo "$demo" --seed "$seed"
