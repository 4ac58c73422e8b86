#!/usr/bin/env bash
# The GNU parallel recipe of docs/SCALING.md ("Several hosts with GNU parallel"), run verbatim: the
# code block after the marker comment is extracted from the doc and executed with a hosts.txt that
# names this machine as two slots ("2/:") through --sshloginfile, on a 16-episode sweep in 3 shards.
# Its merged file must equal a single-process run episode for episode (timing fields aside), and
# running the recipe again must run nothing. ":" is parallel's local login: the slots, the job
# distribution and --sshloginfile are exercised, the ssh transport itself is not. About 15 s.
#
#   tests/scaleout/parallel_hosts_test.sh [path/to/ddpnav]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ddpnav="$(realpath "${1:-$repo/build/ddpnav}")"
t_begin=$(date +%s.%N)
fail() {
  echo "parallel_hosts_test: FAIL: $*" >&2
  exit 1
}
command -v parallel >/dev/null || fail "GNU parallel not found: run scripts/setup.sh"
command -v jq >/dev/null || fail "jq not found: run scripts/setup.sh"
[ -x "$ddpnav" ] || fail "no ddpnav at $ddpnav (build first)"

S="$(mktemp -d /tmp/ddpnav-parallel-test.XXXXXX)"
trap 'rm -rf "$S"' EXIT
mkdir -p "$S/bin"
ln -s "$ddpnav" "$S/bin/ddpnav"  # the recipe calls ddpnav from PATH, as on a host that installed it
export PATH="$S/bin:$PATH"

# The recipe: the first ```sh block after the marker line in docs/SCALING.md.
recipe="$(awk '/<!-- tests\/scaleout\/parallel_hosts_test.sh runs the next block -->/ {found=1; next}
               found && /^```sh$/ {inside=1; next}
               inside && /^```$/ {exit}
               inside {print}' "$repo/docs/SCALING.md")"
[ -n "$recipe" ] || fail "no recipe block after the marker in docs/SCALING.md"
grep -q -- "--sshloginfile hosts.txt" <<<"$recipe" || fail "the recipe does not use --sshloginfile hosts.txt"

cd "$S"
echo "2/:" >hosts.txt  # this machine, two shards at a time
# The recipe's settings (the doc's block before it sets them for Table I).
sweep="--worlds gen:1-4 --planners dwa,ddp --speeds 1.0,2.0"
shards=3
threads=1
bash -euo pipefail -c "sweep='$sweep' shards=$shards threads=$threads; $recipe" >recipe.log 2>&1 ||
  fail "the recipe failed: $(tail -20 recipe.log)"
[ -s results/all.jsonl ] || fail "the recipe wrote no results/all.jsonl"
for k in $(seq "$shards"); do [ -s "results/part_$k.jsonl" ] || fail "no results/part_$k.jsonl"; done

# shellcheck disable=SC2086  # $sweep is a list of options
ddpnav bench $sweep --jobs 2 --quiet --out single.jsonl
strip='select(.type=="episode") | del(.timing, .plan_ms_median, .plan_ms_max)'  # volatile_episode_fields
diff <(jq -cS "$strip" single.jsonl | sort) <(jq -cS "$strip" results/all.jsonl | sort) >diff.txt ||
  fail "the recipe's merged file differs from the single run: $(head -c 2000 diff.txt)"
[ "$(jq -c 'select(.type=="episode")' single.jsonl | wc -l)" = 16 ] || fail "the single run does not hold 16 episodes"
grep -q "Complete: all 16 planned episodes are present." results/report.md || fail "the recipe's report is not complete"

# Again: every shard is complete, so nothing runs and the merged file is the same.
cp results/all.jsonl first.jsonl
bash -euo pipefail -c "sweep='$sweep' shards=$shards threads=$threads; $recipe" >again.log 2>&1 || fail "the rerun failed"
[ "$(grep -c '(0 run now' again.log)" = "$shards" ] || fail "the rerun ran episodes: $(grep 'run now' again.log)"
diff <(jq -cS "$strip" first.jsonl) <(jq -cS "$strip" results/all.jsonl) >/dev/null || fail "the rerun changed the merged file"
echo "parallel_hosts_test: PASS in $(awk -v a="$t_begin" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}') s" >&2
