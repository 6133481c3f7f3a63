#!/usr/bin/env bash
# Runs each libFuzzer target of BUILD (fuzz/CMakeLists.txt) for SECONDS under ASan and UBSan,
# from its seed corpus fuzz/corpus/<target>/ (the inputs it finds go to BUILD/fuzz-corpus/, not
# into the repository). Fails on a crash, a sanitizer report, a leak or an input that takes more
# than 10 s (a hang); the input that did it is saved as BUILD/fuzz-artifacts/<target>-*.
# Usage: scripts/fuzz.sh BUILD SECONDS
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
seconds=$2
mkdir -p "$build/fuzz-artifacts"
status=0
for source in fuzz/*_fuzz.cpp; do
  name=$(basename "$source" _fuzz.cpp)
  mkdir -p "$build/fuzz-corpus/$name"
  log="$build/fuzz-$name.log"
  if "$build/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$name-" \
      "$build/fuzz-corpus/$name" "fuzz/corpus/$name" >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    echo "fuzz_$name: ${runs:-?} inputs in $seconds s, no failure"
  else
    echo "fuzz_$name FAILED (log: $log; the input: $build/fuzz-artifacts/$name-*):"
    grep -m 20 -E "ERROR|SUMMARY|unclear message|Test unit written|terminate|what\(\)" "$log" || tail -20 "$log"
    status=1
  fi
done
exit $status
