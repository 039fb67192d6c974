#!/usr/bin/env bash
# Hot-swap benchmark (issue 5, docs/performance.md): N swaps between two plugins at 1 kHz in timer
# mode against a real rotorlab-sim; prints the request-to-commit latency in cycles and the cycle
# time p99.9 during the storm against 3 s of steady state measured just before, in the same run.
# It is the storm test of tests/integration/hot_swap_test.cpp with more swaps.
# Usage: bench/swap.sh [BUILD_DIR] [SWAPS]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
swaps=${2:-5000}
source "$(dirname "$0")/stack.sh"
roudi_start
ROTORLAB_SWAPS=$swaps "$build/tests/hot_swap_tests" --gtest_filter='HotSwap.Storm*' 2>/dev/null | grep -E "swaps in|OK|FAILED"
roudi_stop
