#!/usr/bin/env bash
# Hot-swap benchmark (issue 5, docs/performance.md): N swaps between two plugins at 1 kHz in timer
# mode against a real rotorlab-sim; prints the request-to-commit latency in cycles and the cycle
# time p99.9 during the storm against 3 s of steady state measured just before, in the same run.
# It is the storm test of tests/integration/hot_swap_test.cpp with more swaps.
# Usage: bench/swap.sh [BUILD_DIR] [SWAPS]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
swaps=${2:-5000}
started_roudi=""
if ! pgrep -x iox-roudi >/dev/null; then
  iox-roudi -l warning >/dev/null 2>&1 &
  started_roudi=$!
  for _ in $(seq 100); do [ -e /dev/shm/iceoryx_mgmt ] && break; sleep 0.05; done
fi
ROTORLAB_SWAPS=$swaps "$build/tests/hot_swap_tests" --gtest_filter='HotSwap.Storm*' 2>/dev/null | grep -E "swaps in|OK|FAILED"
if [ -n "$started_roudi" ]; then kill "$started_roudi"; wait "$started_roudi" 2>/dev/null || true; fi
