#!/usr/bin/env bash
# Runs each libFuzzer target (in the sanitizer build, build-asan/, building them first) for a while from a seed
# corpus made by scripts/fuzz_corpus.sh. A crash, sanitizer report, broken contract, timeout or
# out-of-memory stops it with the reproducer saved under $build/fuzz-artifacts/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 60 s, every target)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DDPNAV_ASAN_BUILD:-build-asan}
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(barn_text_world gazebo_world npy_path config sweep_jsonl)
# The targets live in the sanitizer build; configure it and build only them when needed.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="${DDPNAV_ASAN_CXX:-clang++-14}" \
  -DDDPNAV_SANITIZE=ON -DDDPNAV_FUZZ=ON -DDDPNAV_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
[ -d "$build/fuzz-seeds" ] || ./scripts/fuzz_corpus.sh "$build/fuzz-seeds"
mkdir -p "$build/fuzz-artifacts"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
for t in "${targets[@]}"; do
  exe="$build/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz: $exe not built (needs clang: scripts/sanitize.sh)" >&2; exit 1; }
  corpus="$build/fuzz-corpus/$t"
  mkdir -p "$corpus"
  dict=()
  [ -f "fuzz/$t.dict" ] && dict=(-dict="fuzz/$t.dict")
  [ -f "$build/fuzz-seeds/$t.dict" ] && dict=(-dict="$build/fuzz-seeds/$t.dict")
  # The minimised corpus of the hour-long campaign, where it is ours to keep (fuzz/corpus/: config
  # and sweep_jsonl; the other targets' corpora are mutated BARN data, which the repository does
  # not hold), is read like the seeds.
  kept=()
  [ -d "fuzz/corpus/$t" ] && kept=("fuzz/corpus/$t")
  # New inputs go to $corpus; the seeds are read only. -timeout: one input over 10 s is a hang.
  # A fixed -seed (DDPNAV_FUZZ_SEED, default 1) makes CI's short runs repeat the same inputs.
  "$exe" "$corpus" "$build/fuzz-seeds/$t" "${kept[@]}" "${dict[@]}" -seed="${DDPNAV_FUZZ_SEED:-1}" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$t-" 2>"$build/fuzz-$t.log" || {
    tail -n 40 "$build/fuzz-$t.log" >&2
    echo "fuzz: $t FAILED (log $build/fuzz-$t.log)" >&2
    exit 1
  }
  echo "fuzz: $t $(grep -E '^stat::number_of_executed_units' "$build/fuzz-$t.log" | awk '{print $2}') executions in ${seconds} s," \
    "$(grep -E '^#[0-9]+.*(cov|ft):' "$build/fuzz-$t.log" | tail -n 1 | grep -oE 'cov: [0-9]+ ft: [0-9]+')"
done
