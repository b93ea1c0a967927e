#!/usr/bin/env bash
# Runs one libFuzzer harness for a bounded time on a fresh corpus seeded from SEED files.
#   run_fuzzer.sh BINARY SECONDS WORKDIR [SEED...]
# Exit 0 when the run finished clean; libFuzzer's status (and the crash input) otherwise.
set -euo pipefail
bin=$1 seconds=$2 work=$3
shift 3
rm -rf "$work"
mkdir -p "$work/corpus" "$work/artifacts"
for s in "$@"; do
  [ -f "$s" ] && cp "$s" "$work/corpus/"
done
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
"$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -timeout=10 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>"$work/log.txt" || {
  status=$?
  tail -n 60 "$work/log.txt" >&2
  echo "run_fuzzer: $bin failed (status $status); inputs in $work/artifacts" >&2
  exit $status
}
grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+.*DONE)" "$work/log.txt" || true
echo "run_fuzzer: $(basename "$bin") ran clean for ${seconds}s"
