#!/usr/bin/env bash
# Builds ddpnav with AddressSanitizer + UndefinedBehaviorSanitizer (clang, build-asan/) and runs the
# whole ctest suite there; any sanitizer report fails the run. The same build holds the libFuzzer
# targets (fuzz/), which scripts/fuzz.sh runs. Extra arguments go to ctest (e.g. -R Config).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DDPNAV_ASAN_BUILD:-build-asan}
cxx=${DDPNAV_ASAN_CXX:-clang++-14}
start=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DDDPNAV_SANITIZE=ON -DDDPNAV_FUZZ=ON -DDDPNAV_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"
built=$(date +%s)
# halt_on_error: a report fails the test. The suppression file names third-party leaks only.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "$@"
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s"
