#!/usr/bin/env bash
# `make test`: the whole suite under ctest. A skipped test is reported as skipped (ctest "Not Run
# (Skipped)", see rotorlab_report_skips); with CI=true any skip fails the run, naming the test and
# the reason it gave, because a skip is not a pass. Usage: scripts/run-tests.sh BUILD_DIR JOBS
set -uo pipefail
build=$1
jobs=$2
log=$(mktemp)
trap 'rm -f "$log"' EXIT
(cd "$build" && ctest --output-on-failure -j "$jobs") 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
skipped=$(sed -n '/The following tests did not run:/,/^$/p' "$log" | grep -E '\(Skipped\)' | sed -E 's/^[[:space:]]*[0-9]+ - ([^ ]+).*/\1/' || true)
if [ -n "$skipped" ]; then
  for t in $skipped; do
    # The reason the test gave: its own "skipped" lines in ctest's log of this run.
    # GoogleTest: "file:line: Skipped" then the message; scripts: a line "skipped: why".
    reason=$(awk -v name="$t" '$0 ~ "Test: " name "$" {on = 1; next}
      on && /^[0-9]+\/[0-9]+ Test: / {exit}
      on && /: Skipped$/ {getline msg; print msg}
      on && /^skipped: / {print}' "$build/Testing/Temporary/LastTest.log" 2> /dev/null | head -3 | tr '\n' ' ')
    echo "skipped: $t: ${reason:-no reason given}"
  done
  if [ "${CI:-}" = true ]; then
    echo "run-tests: $(wc -w <<< "$skipped") test(s) skipped; with CI=true a skip is a failure"
    exit 1
  fi
fi
exit "$rc"
