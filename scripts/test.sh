#!/usr/bin/env bash
# Installs what is missing, builds in build/ and runs every test. A second run reuses build/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/deps.sh"
hudor_install_deps
hudor_build
build="${HUDOR_BUILD_DIR:-$here/../build}"
cd "$build"
ctest --output-on-failure -j "${HUDOR_JOBS:-$(nproc)}" "$@"
