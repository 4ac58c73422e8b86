# Shared by the scale-out tests (sourced, with $test_name set): messages, timing, and the
# episode-for-episode comparison of two sweep files.

fail() {
  echo "$test_name: FAIL: $*" >&2
  exit 1
}
note() { echo "$test_name: $*" >&2; }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1f", b - a}'; }

# Fails unless the two files hold the same episodes, compared without the fields that depend on
# the machine and the moment (volatile_episode_fields in src/bench/sweep_file.cpp: timing,
# plan_ms_median, plan_ms_max, plan_cpu_ms_median), in any order, and with the same config_hash.
same_episodes() {
  local strip='select(.type=="episode") | del(.timing, .plan_ms_median, .plan_ms_max, .plan_cpu_ms_median)' d
  if ! d="$(diff <(jq -cS "$strip" "$1" | sort) <(jq -cS "$strip" "$2" | sort))"; then
    fail "$2 differs from $1 episode for episode: ${d:0:2000}"
  fi
  local hash='select(.type=="header") | .config_hash'
  [ "$(jq -r "$hash" "$1")" = "$(jq -r "$hash" "$2")" ] || fail "$1 and $2 have different config_hash"
}
