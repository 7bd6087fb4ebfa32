#!/usr/bin/env bash
# The last lines of each failed test's output in a ctest log (Testing/Temporary/LastTest.log), the
# lines cut to 400 characters: scripts/test.sh prints them after ctest's summary.
#   scripts/failed_tests.sh LOG [LINES_PER_TEST (25)] [TESTS (4)]
set -euo pipefail
log="${1:?usage: failed_tests.sh LOG [LINES_PER_TEST] [TESTS]}"
lines="${2:-25}"
tests="${3:-4}"
if [ ! -f "$log" ]; then
  echo "failed_tests.sh: no ctest log at $log" >&2
  exit 0
fi
awk -v lines="$lines" -v tests="$tests" '
  /^[0-9]+\/[0-9]+ Test: / { name = $0; sub(/^[0-9]+\/[0-9]+ Test: /, "", name); n = 0; inside = 0; next }
  /^Output:$/ { inside = 1; n = 0; getline; next }
  /^<end of output>$/ { inside = 0; next }
  inside { buffer[n++] = (length($0) > 400 ? substr($0, 1, 400) " [...]" : $0); next }
  /^Test Failed\.$/ || /^Test Fail/ {
    if (shown++ >= tests) { more++; next }
    print "=== failed: " name " (the last " (n < lines ? n : lines) " of " n " lines of its output) ==="
    for (i = (n > lines ? n - lines : 0); i < n; ++i) print buffer[i]
  }
  END { if (more > 0) print "=== and " more " more failed tests: ctest --rerun-failed --output-on-failure in the build folder ===" }
' "$log"
