#!/usr/bin/env bash
# Builds with AddressSanitizer + UndefinedBehaviorSanitizer and runs the test suite, except the
# end-to-end test that simulates two FD 5 % runs of 2 s (ClassifyCli.SlowRun...: over 15 min under
# ASan; its code paths - run, classify, regime-map - are covered by the other tests, and it runs
# in the normal build). Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDISCSIM_SANITIZE=ON -DDISCSIM_WERROR=ON >/dev/null
cmake --build build-asan -j2
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions="$PWD/scripts/lsan.supp" \
  ctest --test-dir build-asan --output-on-failure -j2 -E 'ClassifyCli\.SlowRun' "$@"
