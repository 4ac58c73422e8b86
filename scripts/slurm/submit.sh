#!/usr/bin/env bash
# Submits a ddpnav sweep to Slurm as a K-task job array (task K runs shard K/K_total) and a
# merge-and-report job that runs when the array has ended.
#
#   scripts/slurm/submit.sh --out DIR --tasks K [ddpnav bench options] [-- sbatch options]
#
# e.g. scripts/slurm/submit.sh --out runs/table1 --tasks 32 --barn-dir ~/barn --worlds barn:0-299 \
#        --planners dwa,ddp --speeds 1.0,1.5,2.0 --trials 3 -- --cpus-per-task=8 --time=02:00:00
#
# Prints the array job id, then the merge job id alone on the last line (stdout); what it did goes
# to stderr. The sbatch options (partition, time, account, cpus-per-task, ...) apply to both jobs.
# When the merge job has ended, DIR/merged.jsonl, DIR/report.md and DIR/report.html exist.
# DIR must be on a filesystem every node sees. See docs/SCALING.md.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() {
  echo "usage: $0 --out DIR --tasks K [ddpnav bench options] [-- sbatch options]" >&2
  exit 2
}
bad() {
  echo "submit.sh: $*" >&2
  exit 2
}

out="" tasks="" config_dir=""
bench_args=() sbatch_args=()
while (($#)); do
  case "$1" in
    --) shift; sbatch_args=("$@"); break ;;
    --out) (($# >= 2)) || usage; out="$2"; shift 2 ;;
    --out=*) out="${1#--out=}"; shift ;;
    --tasks) (($# >= 2)) || usage; tasks="$2"; shift 2 ;;
    --tasks=*) tasks="${1#--tasks=}"; shift ;;
    --config-dir) (($# >= 2)) || usage; config_dir="$2"; shift 2 ;;
    --config-dir=*) config_dir="${1#--config-dir=}"; shift ;;
    --shard|--shard=*) bad "--shard is set per array task (from SLURM_ARRAY_TASK_ID and --tasks); leave it out" ;;
    --jobs|--jobs=*) bad "--jobs comes from SLURM_CPUS_PER_TASK; give sbatch --cpus-per-task=N after --" ;;
    -h|--help) usage ;;
    *) [[ "$1" != *$'\n'* ]] || bad "an option holds a newline: '$1'"; bench_args+=("$1"); shift ;;
  esac
done
[ -n "$out" ] || bad "--out DIR is required (the sweep's directory, on a filesystem every node sees)"
[[ "$tasks" =~ ^[1-9][0-9]{0,5}$ ]] || bad "--tasks '$tasks': expected a whole number from 1 to 999999 (the array size)"
for a in "${sbatch_args[@]}"; do
  case "$a" in
    -a|--array|--array=*|-a*) bad "sbatch option '$a': the array is 1-K from --tasks" ;;
    -o|--output|--output=*|-e|--error|--error=*) bad "sbatch option '$a': logs go to DIR/logs" ;;
  esac
done
command -v sbatch >/dev/null || bad "sbatch not found (is this a Slurm login node?)"

# One build for every task: a copy of the binary and of its configuration, taken now, so a rebuild
# or a config edit while tasks wait in the queue cannot mix two builds in one sweep (results are
# only reproducible within one build, see docs/SCALING.md).
ddpnav="${DDPNAV:-}"
[ -n "$ddpnav" ] || ddpnav="$(command -v ddpnav || true)"
[ -n "$ddpnav" ] || ddpnav="$here/../../build/ddpnav"
[ -x "$ddpnav" ] || bad "no ddpnav binary at '$ddpnav' (build it, put it on PATH, or set DDPNAV=/path/to/ddpnav)"
if [ -z "$config_dir" ]; then
  config_dir="$("$ddpnav" --help | sed -n 's/.*--config-dir TEXT=\([^ ]*\).*/\1/p' | head -1)"
  [ -n "$config_dir" ] || config_dir="$here/../../config"
fi
[ -d "$config_dir" ] || bad "--config-dir '$config_dir': not a directory"

mkdir -p "$out"
out="$(cd "$out" && pwd)"
if [ -e "$out/sweep/args" ]; then
  bad "$out already holds a submitted sweep ($out/sweep); rerun its failed tasks with" \
      "'sbatch --array=LIST $here/array_task.sh $out' or use another --out"
fi
mkdir -p "$out/sweep"
cp "$ddpnav" "$out/sweep/ddpnav"
cp -r "$config_dir" "$out/sweep/config"
printf '%s\n' "${bench_args[@]}" >"$out/sweep/args"
echo "$tasks" >"$out/sweep/tasks"

# Catch bad options now, not in every task: the same command with a throwaway output, planned only.
if ! "$out/sweep/ddpnav" --config-dir "$out/sweep/config" bench "${bench_args[@]}" --shard "1/$tasks" \
    --out "$out/sweep/check.jsonl" --dry-run >/dev/null 2>"$out/sweep/check.err"; then
  why="$(grep -v '^$' "$out/sweep/check.err" | head -1)"
  rm -rf "$out/sweep"
  bad "nothing submitted: ddpnav refused the sweep options: $why"
fi
rm -f "$out/sweep/check.jsonl" "$out/sweep/check.err"
mkdir -p "$out/parts" "$out/logs"

array_id="$(sbatch --parsable --job-name=ddpnav-sweep --array="1-$tasks" --requeue --open-mode=append \
  --output="$out/logs/task_%a.log" "${sbatch_args[@]}" "$here/array_task.sh" "$out")"
array_id="${array_id%%;*}"
# afterany, not afterok: a failed task still gets a report that names what is missing (and the merge
# job then fails); with afterok the merge job would wait forever or be cancelled.
if ! merge_id="$(sbatch --parsable --job-name=ddpnav-merge --dependency="afterany:$array_id" \
    --output="$out/logs/merge.log" "${sbatch_args[@]}" "$here/merge_task.sh" "$out")"; then
  scancel "$array_id" || true
  bad "submitting the merge job failed; array job $array_id cancelled"
fi
merge_id="${merge_id%%;*}"
echo "submit.sh: array job $array_id: $tasks task(s), task K runs shard K/$tasks into $out/parts/shard_K.jsonl," \
     "log $out/logs/task_K.log" >&2
echo "submit.sh: merge job $merge_id (after the array): $out/merged.jsonl, $out/report.md, log $out/logs/merge.log" >&2
echo "$array_id"
echo "$merge_id"
