#!/usr/bin/env bash
# One task of a ddpnav sweep array (submitted by scripts/slurm/submit.sh): runs shard
# SLURM_ARRAY_TASK_ID/K of the sweep recorded in DIR/sweep with SLURM_CPUS_PER_TASK threads.
# A requeued or resubmitted task resumes its own file DIR/parts/shard_ID.jsonl.
#
#   sbatch --array=1-K ... array_task.sh DIR      (what submit.sh does)
#   sbatch --array=3,7 ... array_task.sh DIR      (rerun failed tasks of the sweep in DIR)
set -euo pipefail
dir="${1:?usage: array_task.sh DIR (the --out of submit.sh)}"
[ -f "$dir/sweep/args" ] || { echo "array_task.sh: $dir/sweep/args not found: not a sweep from submit.sh" >&2; exit 2; }
: "${SLURM_ARRAY_TASK_ID:?array_task.sh runs as a task of a job array (sbatch --array=1-K)}"
shards="$(cat "$dir/sweep/tasks")"
# The shard count is the size of the array submit.sh queued (its SLURM_ARRAY_TASK_COUNT), recorded in
# DIR/sweep/tasks, so that a resubmission of a few indices (--array=3,7) still runs shards 3/K, 7/K.
if [ "${SLURM_ARRAY_TASK_MIN:-}" = 1 ] && [ "${SLURM_ARRAY_TASK_MAX:-}" = "$shards" ] &&
    [ -n "${SLURM_ARRAY_TASK_COUNT:-}" ] && [ "$SLURM_ARRAY_TASK_COUNT" != "$shards" ]; then
  echo "array_task.sh: array of $SLURM_ARRAY_TASK_COUNT tasks but the sweep has $shards shards" >&2
  exit 2
fi
task="$SLURM_ARRAY_TASK_ID"
if ((task < 1 || task > shards)); then
  echo "array_task.sh: task $task is outside the sweep's shards 1-$shards" >&2
  exit 2
fi
threads="${SLURM_CPUS_PER_TASK:-1}"
mapfile -t args <"$dir/sweep/args"
echo "array_task.sh: shard $task/$shards, $threads thread(s) on $(hostname), job ${SLURM_JOB_ID:-?}" \
     "(array ${SLURM_ARRAY_JOB_ID:-?}), start $((${SLURM_RESTART_COUNT:-0} + 1)), $(date -u +%FT%TZ) at $(date +%s.%N)" >&2
# exec: Slurm's SIGTERM (scancel, time limit, preemption, requeue) reaches ddpnav itself, which
# starts no new episode, writes those running and exits; the next start resumes the file.
exec "$dir/sweep/ddpnav" --config-dir "$dir/sweep/config" bench "${args[@]}" \
  --jobs "$threads" --shard "$task/$shards" --out "$dir/parts/shard_$task.jsonl"
