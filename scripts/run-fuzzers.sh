#!/usr/bin/env bash
# Runs each libFuzzer target of tests/fuzz for a bounded time from its committed seed corpus
# (tests/fuzz/corpus/<name>), and fails if any finds a crash, a leak, a hang or an out-of-memory.
# Usage: scripts/run-fuzzers.sh BUILD_DIR SECONDS_PER_FUZZER
# New inputs go to BUILD_DIR/fuzz-corpus/<name> (kept between runs, never committed); a crashing
# input is saved as BUILD_DIR/fuzz-artifacts/<name>-crash-* and can be replayed with
#   BUILD_DIR/bin/fuzz_<name> FILE
set -euo pipefail

build=${1:?build dir}
seconds=${2:-20}
here=$(cd "$(dirname "$0")/.." && pwd)
status=0
for name in pif_reader manifest; do
  seeds="$here/tests/fuzz/corpus/${name%_reader}"
  work="$build/fuzz-corpus/$name"
  artifacts="$build/fuzz-artifacts"
  mkdir -p "$work" "$artifacts"
  log="$build/fuzz-$name.log"
  # -rss_limit_mb/-malloc_limit_mb: any single allocation or footprint over 1 GiB is a bug here
  # (the pif target decodes only files whose maps fit in 64 MiB).
  if "$build/bin/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 \
      -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$artifacts/$name-" \
      "$work" "$seeds" >"$log" 2>&1; then
    runs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
    cov=$(grep -E '^#[0-9]+.*(DONE|pulse)' "$log" | tail -1 | grep -oE 'cov: [0-9]+' || true)
    echo "fuzz_$name: ${runs:-?} inputs in ${seconds}s, no crash (${cov:-cov: ?}, corpus $(ls "$work" | wc -l) files)"
  else
    echo "fuzz_$name: FAILED, see $log; the input is in $artifacts/" >&2
    grep -E 'ERROR|SUMMARY|Test unit written' "$log" >&2 || tail -20 "$log" >&2
    status=1
  fi
done
exit $status
