#!/usr/bin/env bash
# The main job. Installs what is missing, builds in build/ (reused on a second run) and runs the
# most complete pipeline the library has today: the JACO + Allegro fingertip kinematics demo.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/deps.sh"
hudor_install_deps
hudor_build
build="${HUDOR_BUILD_DIR:-$here/../build}"
"$build/examples/fk_demo/hudor-fk-demo" "$@"
