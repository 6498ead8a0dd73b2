#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for SECONDS each (make fuzz-smoke: 20, make fuzz:
# FUZZ_SECONDS, default 600). Seeds come from tests/fuzz/corpus/<target>/ (read only); what the
# fuzzer adds goes to BUILD/corpus/<target>/, findings to BUILD/artifacts/<target>/.
# Usage: tests/fuzz/run.sh BUILD_DIR SECONDS [TARGET...]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "$1" && pwd)"
seconds="$2"
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_request fuzz_raster fuzz_image fuzz_multipart)

# -max_len per target: JSON and multipart bodies up to 4 KiB, images up to 8 KiB.
declare -A max_len=([fuzz_request]=4096 [fuzz_raster]=1024 [fuzz_image]=8192 [fuzz_multipart]=8192)
failed=()
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  artifacts="$build/artifacts/$t"
  mkdir -p "$work" "$artifacts"
  dict=()
  [ -f "$here/dict/$t.dict" ] && dict=(-dict="$here/dict/$t.dict")
  echo "== $t: ${seconds} s"
  start=$(date +%s%N)
  # Leak checks per input, except for the multipart target: its in-process server allocates on
  # its own threads between inputs (cache, pool); the ASan suite (make sanitize) checks graspd's
  # leaks at exit instead.
  leaks=1
  [ "$t" = fuzz_multipart ] && leaks=0
  if ASAN_OPTIONS="detect_leaks=$leaks:${ASAN_OPTIONS:-}" \
      "$build/tests/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -detect_leaks=$leaks -max_len="${max_len[$t]}" -print_final_stats=1 -artifact_prefix="$artifacts/" \
      "${dict[@]}" "$work" "$here/corpus/$t" > "$build/$t.log" 2>&1; then
    awk '/stat::number_of_executed_units|stat::peak_rss_mb/ {printf "   %s %s\n", $1, $2}' \
      "$build/$t.log"
    echo "   $t: ok in $(( ($(date +%s%N) - start) / 1000000 )) ms"
  else
    echo "   $t: FAILED (log $build/$t.log; input in $artifacts/)"
    tail -n 40 "$build/$t.log"
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzzing found problems in: ${failed[*]}"
  exit 1
fi
