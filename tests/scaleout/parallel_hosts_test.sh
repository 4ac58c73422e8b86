#!/usr/bin/env bash
# The GNU parallel recipe of docs/SCALING.md ("Several hosts with GNU parallel"), run verbatim: the
# code block after the marker comment is extracted from the doc and executed through --sshloginfile
# with a hosts.txt of two logins, one slot each: ":" (this machine, no ssh) and a host reached by
# ssh, a private sshd on 127.0.0.1 started here (its PATH holds ddpnav, as on a host that installed
# it; parallel's $PARALLEL_SSH gives ssh the test's config). A 16-episode sweep in 3 shards; its
# merged file must equal a single-process run episode for episode (timing fields aside), shards must
# have run over ssh, and running the recipe again must run nothing. Without root (sshd's privilege
# separation) the ssh login is left out and said so. About 30 s on 2 cores.
#
#   tests/scaleout/parallel_hosts_test.sh [path/to/ddpnav]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ddpnav="$(realpath "${1:-$repo/build/ddpnav}")"
test_name=parallel_hosts_test
# shellcheck source=lib.sh
. "$repo/tests/scaleout/lib.sh"
t_begin=$(now)
command -v parallel >/dev/null || fail "GNU parallel not found: run scripts/setup.sh"
command -v jq >/dev/null || fail "jq not found: run scripts/setup.sh"
[ -x "$ddpnav" ] || fail "no ddpnav at $ddpnav (build first)"

S="$(mktemp -d /tmp/ddpnav-parallel-test.XXXXXX)"
sshd_pid=""
cleanup() {
  local rc=$?
  [ -n "$sshd_pid" ] && kill -TERM "$sshd_pid" 2>/dev/null && wait "$sshd_pid" 2>/dev/null
  rm -rf "$S"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 143' TERM INT  # a killed test still runs cleanup
trap 'echo "$test_name: FAIL: line $LINENO: $BASH_COMMAND" >&2' ERR
mkdir -p "$S/bin"
ln -s "$ddpnav" "$S/bin/ddpnav"  # the recipe calls ddpnav from PATH, as on a host that installed it
export PATH="$S/bin:$PATH"

# A host reached by ssh: a private sshd on a free port of 127.0.0.1, key login only.
start_sshd() {
  local port=$((40000 + RANDOM % 20000))
  mkdir -p "$S/ssh" /run/sshd
  ssh-keygen -q -t ed25519 -N "" -f "$S/ssh/host_key"
  ssh-keygen -q -t ed25519 -N "" -f "$S/ssh/id"
  cp "$S/ssh/id.pub" "$S/ssh/authorized_keys"
  cat >"$S/ssh/sshd_config" <<CONF
Port $port
ListenAddress 127.0.0.1
HostKey $S/ssh/host_key
PidFile $S/ssh/sshd.pid
AuthorizedKeysFile $S/ssh/authorized_keys
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
SetEnv PATH=$S/bin:/usr/local/bin:/usr/bin:/bin
CONF
  cat >"$S/ssh/ssh_config" <<CONF
Host ddpnav-test-host
  HostName 127.0.0.1
  Port $port
  User $(id -un)
  IdentityFile $S/ssh/id
  IdentitiesOnly yes
  BatchMode yes
  StrictHostKeyChecking no
  UserKnownHostsFile /dev/null
  LogLevel ERROR
CONF
  "$(command -v sshd)" -D -e -f "$S/ssh/sshd_config" 2>"$S/ssh/sshd.log" &
  sshd_pid=$!
  for _ in $(seq 100); do ssh -F "$S/ssh/ssh_config" ddpnav-test-host true 2>/dev/null && return; sleep 0.1; done
  fail "the private sshd does not let us in: $(tail -5 "$S/ssh/sshd.log")"
}
ssh_host=""
if [ "$(id -u)" = 0 ] && command -v sshd >/dev/null && command -v ssh >/dev/null; then
  start_sshd
  ssh_host=ddpnav-test-host
  export PARALLEL_SSH="ssh -F $S/ssh/ssh_config"
else
  echo "parallel_hosts_test: no ssh login (needs root and openssh-server): two local slots only" >&2
fi

# The recipe: the first ```sh block after the marker line in docs/SCALING.md.
recipe="$(awk '/<!-- tests\/scaleout\/parallel_hosts_test.sh runs the next block -->/ {found=1; next}
               found && /^```sh$/ {inside=1; next}
               inside && /^```$/ {exit}
               inside {print}' "$repo/docs/SCALING.md")"
[ -n "$recipe" ] || fail "no recipe block after the marker in docs/SCALING.md"
grep -q -- "--sshloginfile hosts.txt" <<<"$recipe" || fail "the recipe does not use --sshloginfile hosts.txt"

cd "$S"
if [ -n "$ssh_host" ]; then
  printf '1/:\n1/%s\n' "$ssh_host" >hosts.txt  # this machine, and the same one again over ssh
else
  echo "2/:" >hosts.txt
fi
# The recipe's settings (the doc's block before it sets them for Table I).
sweep="--worlds gen:1-4 --planners dwa,ddp --speeds 1.0,2.0"
shards=3
threads=1
bash -euo pipefail -c "sweep='$sweep' shards=$shards threads=$threads; $recipe" >recipe.log 2>&1 ||
  fail "the recipe failed: $(tail -20 recipe.log)"
[ -s results/all.jsonl ] || fail "the recipe wrote no results/all.jsonl"
if [ -n "$ssh_host" ]; then
  logins=$(grep -c "Accepted publickey" "$S/ssh/sshd.log" || true)
  ((logins >= 2)) || fail "no shard ran over ssh ($logins ssh login(s), one of them the test's own check)"
fi
for k in $(seq "$shards"); do [ -s "results/part_$k.jsonl" ] || fail "no results/part_$k.jsonl"; done

# shellcheck disable=SC2086  # $sweep is a list of options
ddpnav bench $sweep --jobs 2 --quiet --out single.jsonl
same_episodes single.jsonl results/all.jsonl
# The comparison itself notices one changed field of one episode.
jq -c 'if .type == "episode" and .trial == 0 and .world == "gen:1" and .planner == "dwa" then .time += 0.001 else . end' \
  results/all.jsonl >tampered.jsonl
if (same_episodes single.jsonl tampered.jsonl) 2>/dev/null; then fail "same_episodes missed a changed episode"; fi
[ "$(jq -c 'select(.type=="episode")' single.jsonl | wc -l)" = 16 ] || fail "the single run does not hold 16 episodes"
grep -q "Complete: all 16 planned episodes are present." results/report.md || fail "the recipe's report is not complete"

# Again: every shard is complete, so nothing runs and the merged file is the same.
cp results/all.jsonl first.jsonl
bash -euo pipefail -c "sweep='$sweep' shards=$shards threads=$threads; $recipe" >again.log 2>&1 || fail "the rerun failed"
[ "$(grep -c '(0 run now' again.log)" = "$shards" ] || fail "the rerun ran episodes: $(grep 'run now' again.log)"
same_episodes first.jsonl results/all.jsonl
note "PASS (hosts: $(paste -sd ' ' hosts.txt)) in $(secs "$t_begin" "$(now)") s"
