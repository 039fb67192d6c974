#!/usr/bin/env bash
# Build the libFuzzer targets with clang in BUILD_DIR/fuzz and run each for SECONDS (default 20:
# the brief run of .ci/run; give 600 or more for a real campaign). Seeds: the shipped deployments
# and scenarios, tests/fuzz/corpus_command/ and tests/fuzz/corpus_web/. New inputs go to BUILD_DIR/fuzz/corpus-*; a
# crash leaves its input in BUILD_DIR/fuzz/ and fails the run. Usage: tests/fuzz/run.sh BUILD_DIR [SECONDS]
set -euo pipefail
build=$1
seconds=${2:-20}
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=$build/fuzz
# Without clang the run skips (exit 77: ctest reports it skipped, and CI fails on it).
command -v clang++ >/dev/null || { echo "skipped: fuzz: clang++ not installed (scripts/install-deps.sh installs it)" >&2; exit 77; }
cmake -S "$here" -B "$out" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug > "$out.configure.log" 2>&1 || { cat "$out.configure.log"; exit 1; }
ninja -C "$out" fuzz_config fuzz_command fuzz_web > "$out.build.log" 2>&1 || { cat "$out.build.log"; exit 1; }
mkdir -p "$out/corpus-config" "$out/corpus-command" "$out/corpus-web"
cp "$src"/config/*.toml "$src"/experiments/*.toml "$out/corpus-config/" 2>/dev/null || true
cp "$here"/corpus_command/* "$out/corpus-command/"
cp "$here"/corpus_web/* "$out/corpus-web/"
status=0
for target in config command web; do
  echo "fuzz: fuzz_$target for $seconds s"
  rc=0
  (cd "$out" && ./fuzz_$target -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "corpus-$target" > "fuzz_$target.log" 2>&1) || rc=1
  grep -q "SUMMARY:" "$out/fuzz_$target.log" && rc=1  # a sanitizer's report, even one that let the run go on
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|ERROR|SUMMARY" "$out/fuzz_$target.log" || true
  if [ $rc -ne 0 ]; then tail -40 "$out/fuzz_$target.log"; status=1; fi
done
exit $status
