#!/usr/bin/env bash
# Installs what is missing, builds in build/ and runs every test. A second run reuses build/.
#   scripts/test.sh              Release build, all tests
#   scripts/test.sh --sanitize   the same under AddressSanitizer + UBSan, in build-sanitize/
#   other arguments go to ctest (e.g. -R kinematics)
# The ROS bridge tests (tests/ros) start their own rosmaster, each on a free loopback port, and
# their fake drivers; without ROS 1 they are one skipped test (a failure when CI is set).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/deps.sh"
cmake_args=()
ctest_args=()
for arg in "$@"; do
  case "$arg" in
    --sanitize)
      export HUDOR_BUILD_DIR="${HUDOR_BUILD_DIR:-$here/../build-sanitize}"
      cmake_args+=(-DHUDOR_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHUDOR_BUILD_BENCH=OFF)
      # OSMesa's own small per-context leak is not ours (tests/lsan.supp says why). Its statistics
      # are not printed: they would follow an app's last line, which the tests read.
      export LSAN_OPTIONS="suppressions=$here/../tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}" ;;
    *) ctest_args+=("$arg") ;;
  esac
done
hudor_install_deps
hudor_build "${cmake_args[@]}"
cd "${HUDOR_BUILD_DIR:-$here/../build}"
status=0
ctest --output-on-failure -j "${HUDOR_JOBS:-$(nproc)}" "${ctest_args[@]}" || status=$?
if [ "$status" -ne 0 ]; then
  # The end of each failed test's output once more, after ctest's summary: a log read from its end
  # (CI's) shows why a test failed, not only which.
  bash "$here/failed_tests.sh" Testing/Temporary/LastTest.log
fi
exit "$status"
