#!/usr/bin/env bash
# Runs netpen's libFuzzer targets (build/fuzz, `cmake --preset fuzz`; docs/fuzzing.md).
#   scripts/fuzz.sh [TARGET...] [-- LIBFUZZER_FLAGS...]
# Each target (default: all of fuzz/corpus/*) runs on a scratch copy of its seed corpus, so new
# inputs never land in the repository, with its dictionary if fuzz/TARGET.dict exists. Default flags:
# -max_total_time=5 (the smoke run of `make fuzz-smoke`); pass e.g. -- -runs=1000000 for a long run.
# A crash, leak, timeout or out-of-memory makes libFuzzer write BUILD/fuzz-artifacts/TARGET/crash-...
# and this script exit non-zero after the remaining targets. Prints one line per target:
#   fuzz_TARGET: OK, N runs in S s (E exec/s), coverage C, corpus K
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FUZZ_BUILD:-$root/build/fuzz}"
targets=()
flags=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; flags=("$@"); break; fi
  targets+=("$1"); shift
done
if [ ${#targets[@]} -eq 0 ]; then
  for d in "$root"/fuzz/corpus/*/; do targets+=("$(basename "$d")"); done
fi
if [ ${#flags[@]} -eq 0 ]; then flags=(-max_total_time=5); fi
scratch="$(mktemp -d /tmp/netpen-fuzz.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT
failed=0
for t in "${targets[@]}"; do
  exe="$build/fuzz/fuzz_$t"
  if [ ! -x "$exe" ]; then echo "fuzz_$t: not built ($exe); cmake --preset fuzz && cmake --build build/fuzz --target fuzzers" >&2; failed=1; continue; fi
  mkdir -p "$scratch/$t" "$build/fuzz-artifacts/$t"
  dict=()
  if [ -f "$root/fuzz/$t.dict" ]; then dict=(-dict="$root/fuzz/$t.dict"); fi
  log="$build/fuzz-artifacts/$t/last.log"
  start=$(date +%s.%N)
  "$exe" -rss_limit_mb=2048 -timeout=10 -max_len=65536 -print_final_stats=1 "${dict[@]}" \
    -artifact_prefix="$build/fuzz-artifacts/$t/" "${flags[@]}" "$scratch/$t" "$root/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  secs=$(echo "$(date +%s.%N) - $start" | bc)
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}')
  cov=$(grep -oE '(DONE|INITED) +cov: [0-9]+' "$log" | tail -1 | awk '{print $NF}')
  corp=$(grep -oE 'corp: [0-9]+' "$log" | tail -1 | awk '{print $2}')
  if [ $rc -eq 0 ]; then
    printf 'fuzz_%s: OK, %s runs in %.0f s (%.0f exec/s), coverage %s, corpus %s\n' "$t" "${runs:-?}" "$secs" \
      "$(echo "${runs:-0} / $secs" | bc -l)" "${cov:-?}" "${corp:-?}"
  else
    echo "fuzz_$t: FAILED (exit $rc); log $log, artifacts in $build/fuzz-artifacts/$t/" >&2
    grep -E "ERROR|SUMMARY|netpen fuzz finding|Test unit written" "$log" | head -5 >&2
    failed=1
  fi
done
exit $failed
