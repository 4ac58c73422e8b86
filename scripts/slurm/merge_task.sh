#!/usr/bin/env bash
# The merge-and-report job of a ddpnav sweep (submitted by scripts/slurm/submit.sh after the array):
# DIR/parts/shard_*.jsonl -> DIR/merged.jsonl, DIR/report.md, DIR/report.html. A sweep with missing
# episodes (a task failed or was cancelled) is still merged and reported, the report says what is
# missing, and the job exits 1. Rerun it (sbatch merge_task.sh DIR) after rerunning those tasks.
set -euo pipefail
dir="${1:?usage: merge_task.sh DIR (the --out of submit.sh)}"
shopt -s nullglob
parts=("$dir"/parts/shard_*.jsonl)
if ((${#parts[@]} == 0)); then
  echo "merge_task.sh: no shard file in $dir/parts: no array task started" >&2
  exit 1
fi
"$dir/sweep/ddpnav" merge "$dir/merged.jsonl" "${parts[@]}"
"$dir/sweep/ddpnav" report "$dir/merged.jsonl" --markdown "$dir/report.md" --html "$dir/report.html" --require-complete
echo "merge_task.sh: $dir/merged.jsonl, $dir/report.md and $dir/report.html are complete ($(date -u +%FT%TZ))" >&2
