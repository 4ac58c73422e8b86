#!/usr/bin/env bash
# scripts/slurm against a real Slurm (Debian's slurmctld/slurmd/munge, installed by scripts/setup.sh):
# a private one-node cluster in a scratch folder runs a 32-episode sweep as a 4-task array through
# scripts/slurm/submit.sh. One task is killed with SIGKILL part-way and requeued, another is
# requeued while it runs (Slurm's own SIGTERM); both must resume their files. The merged result must
# equal a single-process run episode for episode (timing fields aside), with no episode lost or run
# twice. Bad submit.sh input must be refused (one line, exit 2, nothing queued). Everything it
# starts is stopped by PID on exit, failure included. It then reruns one index the way
# docs/SCALING.md says for a failed task. 35 to 55 s on 2 cores.
#
#   tests/scaleout/slurm_test.sh [path/to/ddpnav]      (KEEP=1 keeps the scratch folder)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
ddpnav="$(realpath "${1:-$repo/build/ddpnav}")"
test_name=slurm_test
# shellcheck source=lib.sh
. "$repo/tests/scaleout/lib.sh"
t_begin=$(now)

for c in slurmctld slurmd sbatch scontrol squeue sinfo scancel munge munged setpriv jq; do
  command -v "$c" >/dev/null || fail "$c not found: run scripts/setup.sh"
done
[ -x "$ddpnav" ] || fail "no ddpnav at $ddpnav (build first)"
if [ "$(id -u)" != 0 ]; then
  echo "slurm_test: SKIPPED: needs root (munged runs as the munge user, slurmd as root)" >&2
  exit 0
fi

S="$(mktemp -d /tmp/ddpnav-slurm-test.XXXXXX)"
chmod 755 "$S"  # munged (as munge) must reach its folder inside
pids=()         # daemons, in start order; stopped in reverse
export SLURM_CONF="$S/slurm.conf"

# This cluster's job steps: slurmstepd processes that inherited our SLURM_CONF from our slurmd.
our_steps() {
  local p
  for p in $(pgrep -x slurmstepd); do
    # stderr first: a step that exits between pgrep and the read makes the redirection fail, quietly.
    tr '\0' '\n' 2>/dev/null <"/proc/$p/environ" | grep -qxF "SLURM_CONF=$SLURM_CONF" && echo "$p"
  done
  return 0
}

cleanup() {
  local rc=$?
  trap - EXIT
  set +e
  if ((${#pids[@]})) && squeue -h >/dev/null 2>&1; then
    scancel --quiet "--user=$(id -un)" 2>/dev/null
    for _ in $(seq 300); do [ -z "$(squeue -h -o %i 2>/dev/null)$(our_steps)" ] && break; sleep 0.1; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$p" 2>/dev/null && kill -KILL "$p"
  done
  # Job steps that outlived the daemons (slurmstepd ignores SIGTERM) and the tasks under them.
  for p in $(our_steps); do
    echo "slurm_test: stopping a leftover job step, PID $p" >&2
    for c in $(pgrep -P "$p"); do kill -KILL "$c" 2>/dev/null; done
    kill -KILL "$p" 2>/dev/null
  done
  if ((rc != 0)); then
    for f in "$S"/slurmctld.log "$S"/slurmd.log "$S"/run/logs/*.log; do
      [ -f "$f" ] && { echo "---- $f (tail)" >&2; tail -n 25 "$f" >&2; }
    done
  fi
  if [ "${KEEP:-0}" = 1 ]; then note "kept $S"; else rm -rf "$S"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 143' TERM INT  # a killed test still runs cleanup
trap 'echo "$test_name: FAIL: line $LINENO: $BASH_COMMAND" >&2' ERR


start_cluster() {
  # munged wants its key private and its socket's folder open to all.
  mkdir -p "$S/munge" "$S/munge-run" "$S/state" "$S/spool"
  head -c 1024 /dev/urandom >"$S/munge/munge.key"
  chown -R munge:munge "$S/munge" "$S/munge-run"
  chmod 700 "$S/munge"
  chmod 755 "$S/munge-run"
  chmod 400 "$S/munge/munge.key"
  # setpriv replaces itself with munged, so $! is the daemon's own PID.
  setpriv --reuid=munge --regid=munge --init-groups munged --foreground --key-file="$S/munge/munge.key" \
    --socket="$S/munge-run/munge.socket" --pid-file="$S/munge-run/munged.pid" --log-file="$S/munge/munged.log" \
    --seed-file="$S/munge/munged.seed" >"$S/munged.out" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do munge -S "$S/munge-run/munge.socket" -n >/dev/null 2>&1 && break; sleep 0.1; done
  munge -S "$S/munge-run/munge.socket" -n >/dev/null || fail "munged did not start"

  local mem=$(($(free -m | awk '/^Mem:/ {print $2}') / 2))
  local port=$((20000 + RANDOM % 20000))  # not Slurm's 6817/6818: a real cluster may be running here
  # One setting per line (Slurm 22.05 rejects several on one line); see ../shared/notes/slurm-local.md.
  cat >"$SLURM_CONF" <<CONF
ClusterName=ddpnavtest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$S/munge-run/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MailProg=/bin/true
DependencyParameters=kill_invalid_depend
KillWait=10
MinJobAge=600
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/slurmctld.log
SlurmdLogFile=$S/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  slurmctld -D -i >"$S/slurmctld.out" 2>&1 &
  pids+=($!)
  slurmd -D -N localhost >"$S/slurmd.out" 2>&1 &
  pids+=($!)
  for _ in $(seq 300); do [ "$(sinfo -h -n localhost -o %T 2>/dev/null)" = idle ] && return; sleep 0.1; done
  fail "the node never became idle: $(sinfo -h -n localhost -o '%T %E' 2>&1)"
}

job_state() { scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }
episodes_in() { if [ -f "$1" ]; then grep -c '"type":"episode"' "$1" || true; else echo 0; fi; }
wait_state() {  # JOB REGEX: until the job's state matches (30 s at most)
  for _ in $(seq 600); do [[ "$(job_state "$1")" =~ ^($2)$ ]] && return; sleep 0.05; done
  fail "job $1 is $(job_state "$1"), not $2"
}
planned_in() { "$ddpnav" bench "${sweep[@]}" --shard "$1/$tasks" --out /dev/null --dry-run 2>&1 | sed -n 's/.*dry run: \([0-9]*\) episodes.*/\1/p'; }

start_cluster
t_cluster=$(now)
note "cluster up in $(secs "$t_begin" "$t_cluster") s ($SLURM_CONF)"

# 4 worlds x 2 planners x 2 speeds x 2 trials = 32 episodes; 4 tasks of one CPU each, two at a time.
sweep=(--worlds gen:1-4 --planners dwa,ddp --speeds 1.0,2.0 --trials 2)
tasks=4
single="$S/single.jsonl"
"$ddpnav" bench "${sweep[@]}" --jobs "$(nproc)" --quiet --out "$single"
t_single=$(now)
note "single process, --jobs $(nproc): $(secs "$t_cluster" "$t_single") s"
declare -A planned
for t in $(seq "$tasks"); do planned[$t]=$(planned_in "$t"); done

# Bad input: one line on stderr, exit status 2, nothing queued.
for bad_args in "--tasks 0 ${sweep[*]}" "--tasks 2 ${sweep[*]} --shard 1/2" "--tasks 2 ${sweep[*]} --jobs 4" \
    "--tasks 2 --worlds gen:1-2 --planners no-such --speeds 1.0" "--tasks 2 ${sweep[*]} -- --array=1-3"; do
  # shellcheck disable=SC2086  # the cases are word lists
  if "$repo/scripts/slurm/submit.sh" --out "$S/bad" $bad_args 2>"$S/bad.err"; then fail "submit.sh accepted: $bad_args"; else rc=$?; fi
  ((rc == 2)) && [ "$(wc -l <"$S/bad.err")" = 1 ] || fail "submit.sh $bad_args: exit $rc, stderr: $(cat "$S/bad.err")"
done
[ -z "$(squeue -h -o %i)" ] || fail "a refused submission queued jobs"
rm -rf "$S/bad"

out="$S/run"
ids="$("$repo/scripts/slurm/submit.sh" --out "$out" --tasks "$tasks" "${sweep[@]}" -- --cpus-per-task=1 --partition=debug)"
t_submit=$(now)
[ "$(wc -l <<<"$ids")" = 2 ] || fail "submit.sh printed '$ids', expected the array and merge job ids"
array=$(head -1 <<<"$ids")
merge=$(tail -1 <<<"$ids")
[[ "$array" =~ ^[0-9]+$ && "$merge" =~ ^[0-9]+$ ]] || fail "job ids '$array' '$merge'"
note "array job $array, merge job $merge"

# Interrupt two tasks once each has written 2 episodes and has 2 or more left: the first with SIGKILL
# (a crash or a lost node: the running episodes die unwritten), the second with a requeue of the
# running task (Slurm's SIGTERM, as on preemption). Each: snapshot its file's episodes, then requeue.
declare -A snapshot
victims=()
deadline=$(($(date +%s) + 60))
while ((${#victims[@]} < 2)); do
  (($(date +%s) < deadline)) || fail "no task could be caught part-way (victims so far: ${victims[*]:-none})"
  for t in $(seq "$tasks"); do
    [[ " ${victims[*]:-} " == *" $t "* ]] && continue
    f="$out/parts/shard_$t.jsonl"
    n=$(episodes_in "$f")
    ((n >= 2 && n + 2 <= planned[$t])) || continue
    [ "$(job_state "${array}_$t")" = RUNNING ] || continue
    if ((${#victims[@]} == 0)); then
      scancel --signal=KILL --batch "${array}_$t"
      wait_state "${array}_$t" "FAILED|COMPLETED|CANCELLED"
      snapshot[$t]="$(grep '"type":"episode"' "$f")"
      scontrol requeue "${array}_$t"
      how="SIGKILL"
    else
      snapshot[$t]="$(grep '"type":"episode"' "$f")"
      scontrol requeue "${array}_$t"
      how="requeue while running"
    fi
    # A requeued job waits about 150 s to start again; start it at once.
    wait_state "${array}_$t" PENDING
    scontrol update "JobId=${array}_$t" StartTime=now
    victims+=("$t")
    note "task $t: $how after $n of ${planned[$t]} episodes, requeued"
    break
  done
  sleep 0.05
done
[ "$(job_state "$merge")" = PENDING ] || fail "merge job started before the requeued tasks ran ($(job_state "$merge"))"

wait_end() {  # JOB: until it has ended (2 minutes at most); prints its final state
  local s
  for _ in $(seq 1200); do
    s=$(job_state "$1")
    [[ "$s" == COMPLETED || "$s" == FAILED || "$s" == CANCELLED || "$s" == TIMEOUT ]] && break
    sleep 0.1
  done
  echo "$s"
}
s=$(wait_end "$merge")
t_done=$(now)
[ "$s" = COMPLETED ] || fail "merge job $merge ended $s: $(cat "$out/logs/merge.log" 2>/dev/null)"
note "submit to merged report: $(secs "$t_submit" "$t_done") s"

# The outputs submit.sh promises.
[ -s "$out/merged.jsonl" ] && [ -s "$out/report.md" ] && [ -s "$out/report.html" ] || fail "merged.jsonl/report.md/report.html missing"
grep -q "Complete: all 32 planned episodes are present." "$out/report.md" || fail "report.md does not say the sweep is complete"

# Each interrupted task resumed its own file: what it had written before is still there, line for
# line, a later session added the rest, and its log says it resumed.
for t in "${victims[@]}"; do
  f="$out/parts/shard_$t.jsonl"
  before=$(wc -l <<<"${snapshot[$t]}")
  [ "$(grep '"type":"episode"' "$f" | head -n "$before")" = "${snapshot[$t]}" ] || fail "task $t lost or rewrote episodes"
  sessions=$(jq -s '[.[] | select(.type=="episode") | .timing.session] | unique | length' "$f")
  ((sessions >= 2)) || fail "task $t: episodes from $sessions session(s), expected a resumed second one"
  grep -q "already in .*(resumed)" "$out/logs/task_$t.log" || fail "task $t's log shows no resume"
  grep -q "start 2," "$out/logs/task_$t.log" || fail "task $t's log shows no second start"
done

# No episode lost, none run twice: every shard file holds each of its planned keys exactly once.
for t in $(seq "$tasks"); do
  f="$out/parts/shard_$t.jsonl"
  lines=$(episodes_in "$f")
  keys=$(jq -r 'select(.type=="episode") | .key' "$f" | sort -u | wc -l)
  ((lines == keys && keys == planned[$t])) || fail "shard $t: $lines lines, $keys keys, ${planned[$t]} planned"
done

# The merged file equals the single-process run, episode for episode, without the timing fields.
same_episodes "$single" "$out/merged.jsonl"
[ "$(jq -c 'select(.type=="episode")' "$single" | wc -l)" = 32 ] || fail "the single run does not hold 32 episodes"

[ "$(cat "$out"/logs/task_*.log | grep -c 'array_task.sh: shard')" = 6 ] || fail "expected 6 task starts (4 + 2 restarts)"

# What it cost (docs/SCALING.md quotes these lines): per task start, the time from the batch
# script's start (its log line) to ddpnav's first episode starting; from submission to the first
# task; and the whole path against the episodes' compute on this machine's CPUs.
startup=()
for t in $(seq "$tasks"); do
  mapfile -t st < <(sed -n 's/.*array_task.sh: shard .* at \([0-9.]*\)$/\1/p' "$out/logs/task_$t.log")
  mapfile -t fe < <(jq -s -r '[.[] | select(.type=="episode") | .timing] | group_by(.session)
                              | map(map(.finished_unix - .wall_s) | min) | sort | .[]' "$out/parts/shard_$t.jsonl")
  ((${#st[@]} == ${#fe[@]})) || fail "task $t: ${#st[@]} starts in its log but ${#fe[@]} sessions in its file"
  for i in "${!st[@]}"; do startup+=("$(awk -v a="${st[i]}" -v b="${fe[i]}" 'BEGIN {print b - a}')"); done
done
first_start=$(sed -n 's/.*array_task.sh: shard .* at \([0-9.]*\)$/\1/p' "$out"/logs/task_*.log | sort -n | head -1)
compute=$(jq -s '[.[] | select(.type=="episode") | .timing.wall_s] | add' "$out"/parts/shard_*.jsonl)
printf '%s\n' "${startup[@]}" | awk -v q="$(secs "$t_submit" "$first_start")" -v w="$(secs "$t_submit" "$t_done")" \
  -v c="$compute" -v n="$(nproc)" '{s += $1; if ($1 > m) m = $1; k++}
  END {printf "slurm_test: overhead: submission to first task %.2f s; batch script start to first episode %.2f s mean, %.2f s max over %d task starts; submission to merged report %.1f s for %.1f s of episode compute on %d CPUs\n", q, s / k, m, k, w, c, n}' >&2
# Rerunning one index the way docs/SCALING.md says (for a task that failed): it keeps shard 3/4
# although its array has one task, finds the shard complete and runs nothing; the merge again
# gives the same file.
cp "$out/merged.jsonl" "$S/merged_first.jsonl"
a=$(sbatch --parsable --array=3 --requeue --open-mode=append --output="$out/logs/task_%a.log" \
  --cpus-per-task=1 "$repo/scripts/slurm/array_task.sh" "$out")
m=$(sbatch --parsable --dependency=afterany:"$a" --output="$out/logs/merge.log" "$repo/scripts/slurm/merge_task.sh" "$out")
[ "$(wait_end "$m")" = COMPLETED ] || fail "the second merge job did not complete: $(tail -3 "$out/logs/merge.log")"
tail -n 1 "$out/logs/task_3.log" | grep -q "8/8 episodes in .*shard_3.jsonl (0 run now, 8 resumed)" ||
  fail "the rerun of index 3 did not find shard 3/4 complete: $(tail -n 2 "$out/logs/task_3.log")"
same_episodes "$S/merged_first.jsonl" "$out/merged.jsonl"

note "PASS in $(secs "$t_begin" "$(now)") s"
