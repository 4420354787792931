#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang, ASan and UBSan (build-fuzz/) and runs each for
# SECONDS (default 60) from its checked-in seed corpus (fuzz/corpus/<target>/) and the inputs it
# found before (fuzz/regressions/<target>/). New corpus entries go to a working copy outside the
# repository ($DISCSIM_FUZZ_WORK, default /tmp/discsim-fuzz); crash, timeout, leak and OOM inputs
# to $DISCSIM_FUZZ_WORK/artifacts/, and any of them makes the script exit non-zero.
#   scripts/fuzz.sh [seconds-per-target] [target...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
work=${DISCSIM_FUZZ_WORK:-/tmp/discsim-fuzz}
artifacts=$work/artifacts
mkdir -p "$artifacts" "$work/logs"

CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDISCSIM_FUZZ=ON \
  -DBUILD_TESTING=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_targets

# Largest input per target: a few times the largest seed.
declare -A max_len=([fuzz_case_file]=8192 [fuzz_cli_values]=1024 [fuzz_png]=16384
                    [fuzz_checkpoint]=65536 [fuzz_run_checkpoint]=65536 [fuzz_image_loader]=65536)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for t in fuzz_case_file fuzz_cli_values fuzz_png fuzz_checkpoint fuzz_run_checkpoint \
           fuzz_image_loader; do
    [ -x "build-fuzz/fuzz/$t" ] && targets+=("$t")
  done
fi

export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
rows=()
failed=0
for t in "${targets[@]}"; do
  corpus=$work/corpus/$t
  mkdir -p "$corpus" "fuzz/regressions/$t"
  cp -n fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  log=$work/logs/$t.log
  before=$(find "$artifacts" -name "$t-*" | wc -l)
  start=$(date +%s)
  dict=()
  [ -f "fuzz/${t#fuzz_}.dict" ] && dict=(-dict="fuzz/${t#fuzz_}.dict")
  rc=0
  "build-fuzz/fuzz/$t" "${dict[@]}" -max_total_time="$seconds" -max_len="${max_len[$t]:-65536}" -timeout=10 \
    -rss_limit_mb=2560 -print_final_stats=1 -artifact_prefix="$artifacts/$t-" \
    "$corpus" "fuzz/corpus/$t" "fuzz/regressions/$t" >"$log" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))
  found=$(($(find "$artifacts" -name "$t-*" | wc -l) - before))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  status=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$status")
  rows+=("$(printf '%-18s %8s %12s %8s %7s %7s %8s' "$t" "$elapsed" "${execs:-?}" "${rate:-?}" \
    "${cov:-?}" "${ft:-?}" "$found")")
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    failed=1
    echo "fuzz: $t failed (exit $rc); log $log, artifacts $artifacts/$t-*" >&2
    grep -m3 -E 'ERROR|SUMMARY|runtime error|deadly signal' "$log" >&2 || true
  fi
done

printf '%-18s %8s %12s %8s %7s %7s %8s\n' target seconds executions exec/s cov ft crashes
printf '%s\n' "${rows[@]}"
[ "$failed" -eq 0 ] || { echo "fuzz: findings in $artifacts (add them to fuzz/regressions/)" >&2; exit 1; }
