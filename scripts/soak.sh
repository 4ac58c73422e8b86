#!/usr/bin/env bash
# Long-run soak of `ddpnav bench`'s resume (issue 14, part 6). A sweep is run once uninterrupted
# (the reference), then again, round after round, while being stopped at random moments in four
# ways and resumed after each:
#   sigkill  SIGKILL after a random delay: the episodes in flight die unwritten;
#   sigterm  SIGTERM after a random delay: the running episodes finish and are written (exit 130);
#   fsize    a file-size limit (prlimit --fsize) a random number of bytes beyond the file's size:
#            the write that crosses it fails with EFBIG (bench ignores SIGXFSZ), bench cuts the
#            fragment off and exits 2 naming the file (a full quota);
#   enospc   the file on a tmpfs a random number of pages larger than it (a private mount namespace,
#            unshare -m; left out, and said so, where it cannot be mounted): write(2) fails with
#            ENOSPC, and the same (a full disk). After either the file must end on a whole line.
# After each round: `ddpnav report --require-complete` passes, every planned key is in the file
# exactly once, and the episodes equal the reference's episode for episode (timing fields aside,
# tests/scaleout/lib.sh's same_episodes). Rounds repeat until --duration seconds have passed (at
# least one). The kinds, delays and limits come from --seed (SplitMix64), so a failing soak
# replays the same sequence of interruptions (what each one hits still depends on the machine's
# speed); every start is logged in DIR/starts.log. Writes DIR/summary.txt and prints it.
#
#   scripts/soak.sh [--duration S] [--seed N] [--dir DIR] [--ddpnav PATH] [--config-dir DIR]
#                   [--reference FILE] [--max-delay S] [-- BENCH SWEEP OPTIONS]
#
# Every start runs copies made at the beginning, in DIR/frozen/: the binary (--ddpnav, default
# build/ddpnav) and the configuration directory (--config-dir, default config/). Each start reads
# the configuration anew, so a rebuild or a rebase of the tree during a 2-hour soak would otherwise
# change what later starts run (and their resumes would rightly refuse the file).
#
# Without sweep options: --worlds gen:1-3 --planners dwa,ddp --speeds 1.0,2.0 --trials 2 --jobs 2
# (24 episodes), the short form scripts/test.sh runs (about 2 minutes on 2 cores). --reference
# uses an existing uninterrupted sweep file of the same sweep instead of running one. --max-delay
# bounds the signal delays (default: the time of 4 episodes, from the reference). The long form
# (docs/ROBUSTNESS.md, "Soak") takes --duration 7200 and a larger sweep. Exit status 0 when every
# check passed, 1 otherwise, 2 for bad options.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
test_name=soak
# shellcheck source=../tests/scaleout/lib.sh
. "$repo/tests/scaleout/lib.sh"

usage() { echo "soak: $*; usage: scripts/soak.sh [--duration S] [--seed N] [--dir DIR] [--ddpnav PATH] [--config-dir DIR] [--reference FILE] [--max-delay S] [-- SWEEP OPTIONS]" >&2; exit 2; }
duration=0 seed=1 dir="" ddpnav="$repo/build/ddpnav" config_dir="$repo/config" reference="" max_delay=""
while (($#)); do
  case "$1" in
    --duration | --seed | --dir | --ddpnav | --config-dir | --reference | --max-delay) (($# >= 2)) || usage "$1 needs a value" ;;&
    --duration) duration=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --ddpnav) ddpnav=$2; shift 2 ;;
    --config-dir) config_dir=$2; shift 2 ;;
    --reference) reference=$2; shift 2 ;;
    --max-delay) max_delay=$2; shift 2 ;;
    --) shift; break ;;
    *) usage "unknown option '$1'" ;;
  esac
done
[[ "$duration" =~ ^[0-9]+$ ]] || usage "--duration '$duration': whole seconds >= 0"
[[ "$seed" =~ ^[0-9]{1,18}$ ]] || usage "--seed '$seed': an integer of at most 18 digits"
seed=$((10#$seed))
[ -z "$max_delay" ] || [[ "$max_delay" =~ ^[0-9]+(\.[0-9]+)?$ ]] || usage "--max-delay '$max_delay': seconds"
[ -z "$reference" ] || [ -f "$reference" ] || usage "--reference '$reference': no such file"
sweep=("$@")
((${#sweep[@]})) || sweep=(--worlds gen:1-3 --planners dwa,ddp --speeds 1.0,2.0 --trials 2 --jobs 2)
for a in "${sweep[@]}"; do [[ "$a" == --out* ]] && usage "the sweep options must not hold --out (the soak chooses the files)"; done
for c in jq prlimit unshare stat; do command -v "$c" >/dev/null || fail "$c not found: run scripts/setup.sh"; done
[ -x "$ddpnav" ] || fail "no ddpnav at $ddpnav (build first)"
[ -d "$config_dir" ] || usage "--config-dir '$config_dir': no such directory"

keep_dir=1
if [ -z "$dir" ]; then dir="$(mktemp -d /tmp/ddpnav-soak.XXXXXX)"; keep_dir=0; fi
mkdir -p "$dir/mnt"
dir="$(realpath "$dir")"
: >"$dir/starts.log"
bench_pid="" planned=0 rounds=0 checked=0 starts=0 resumes=0 tmpfs_note="untried"
cleanup() {
  local rc=$?
  trap - EXIT
  if [ -n "$bench_pid" ]; then  # a start in flight (and, for enospc, the bench under unshare's bash)
    pkill -KILL -P "$bench_pid" 2>/dev/null
    kill -KILL "$bench_pid" 2>/dev/null
    wait "$bench_pid" 2>/dev/null
  fi
  ((rc == 0)) || ! declare -F write_summary >/dev/null || write_summary FAIL
  if ((rc == 0 && keep_dir == 0)); then rm -rf "$dir"; elif ((rc != 0)); then note "kept $dir (summary.txt, starts.log, logs/)"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 143' TERM INT
mkdir -p "$dir/logs"
t_begin=$(date +%s)

# Freeze the binary and the configuration (see the top); the wrapper finds its copies beside itself.
rm -rf "$dir/frozen"
mkdir -p "$dir/frozen"
cp "$ddpnav" "$dir/frozen/ddpnav.bin"
cp -r "$config_dir" "$dir/frozen/config"
cat >"$dir/frozen/ddpnav" <<'WRAPPER'
#!/bin/sh
here=$(dirname "$0")
exec "$here/ddpnav.bin" --config-dir "$here/config" "$@"
WRAPPER
chmod +x "$dir/frozen/ddpnav"
ddpnav="$dir/frozen/ddpnav"
note "frozen: $(sha256sum "$dir/frozen/ddpnav.bin" | cut -c1-16) binary and $(realpath "$config_dir") copied to $dir/frozen/"

# The plan: how many episodes, and whether a tmpfs can be mounted here (as root, or as a user in a
# user namespace where the kernel allows that).
planned=$("$ddpnav" bench "${sweep[@]}" --out /dev/null --dry-run 2>&1 | sed -n 's/.*dry run: \([0-9]*\) episodes.*/\1/p')
[[ "$planned" =~ ^[1-9][0-9]*$ ]] || fail "bench --dry-run with the sweep options failed: $("$ddpnav" bench "${sweep[@]}" --out /dev/null --dry-run 2>&1 | tail -1)"
unshare_args=(-m)
(($(id -u) == 0)) || unshare_args=(-r -m)
kinds=(sigkill sigterm fsize enospc)
tmpfs_note="available"
if ! unshare "${unshare_args[@]}" sh -c 'mount -t tmpfs -o size=4096 tmpfs "$1"' sh "$dir/mnt" 2>"$dir/logs/tmpfs.err"; then
  kinds=(sigkill sigterm fsize)
  tmpfs_note="not available here ($(head -c 200 "$dir/logs/tmpfs.err" | tr '\n' ' '))"
  note "enospc left out: a tmpfs cannot be mounted: $tmpfs_note"
fi

# The reference: one uninterrupted run of the same sweep.
if [ -z "$reference" ]; then
  reference="$dir/reference.jsonl"
  t0=$(now)
  "$ddpnav" bench "${sweep[@]}" --quiet --out "$reference" 2>"$dir/logs/reference.err" || fail "the reference run failed: $(tail -3 "$dir/logs/reference.err")"
  note "reference: $planned episodes uninterrupted in $(secs "$t0" "$(now)") s"
fi
episode_count() { if [ -f "$1" ]; then grep -c '"type":"episode"' "$1" || true; else echo 0; fi; }
(($(episode_count "$reference") == planned)) || fail "$reference holds $(episode_count "$reference") episodes, the sweep plans $planned"
header_bytes=$(head -n 1 "$reference" | wc -c)
line_bytes=$((($(stat -c %s "$reference") - header_bytes) / planned))
if [ -z "$max_delay" ]; then
  max_delay=$(jq -s '[.[] | select(.type=="episode") | .timing.wall_s] | add / length * 4 | if . < 1 then 1 else . end | . * 100 | round / 100' "$reference")
fi

# SplitMix64 in bash's 64-bit arithmetic (the masks make >> logical): sets r to 31 random bits.
# Bash's own RANDOM is too weak in its low bits for "RANDOM % 4". Never call it in a subshell ($(...)):
# the state would not advance.
rng=$seed
rnd() {
  local z
  rng=$((rng + 0x9e3779b97f4a7c15))
  z=$rng
  z=$(((z ^ ((z >> 30) & 0x3FFFFFFFF)) * 0xbf58476d1ce4e5b9))
  z=$(((z ^ ((z >> 27) & 0x1FFFFFFFFF)) * 0x94d049bb133111eb))
  z=$((z ^ ((z >> 31) & 0x1FFFFFFFF)))
  r=$(((z >> 33) & 0x7FFFFFFF))
}
declare -A kills=([sigkill]=0 [sigterm]=0 [fsize]=0 [enospc]=0)
declare -A effective=([sigkill]=0 [sigterm]=0 [fsize]=0 [enospc]=0)  # the start did not finish the sweep

write_summary() {  # VERDICT
  {
    echo "verdict: $1"
    echo "seed: $seed"
    echo "duration: $duration s asked, $(($(date +%s) - t_begin)) s elapsed"
    echo "sweep: ${sweep[*]} ($planned episodes)"
    echo "reference: $reference"
    echo "rounds: $rounds ($checked complete and checked)"
    echo "starts: $starts ($resumes of them resumed an existing file)"
    echo "interruptions: sigkill ${effective[sigkill]}, sigterm ${effective[sigterm]}, fsize ${effective[fsize]}, enospc ${effective[enospc]} (of sigkill ${kills[sigkill]}, sigterm ${kills[sigterm]}, fsize ${kills[fsize]}, enospc ${kills[enospc]} tried; enospc tmpfs: $tmpfs_note)"
    echo "episodes: $((checked * planned)) in complete rounds, each key once and equal to the reference"
    echo "max delay: $max_delay s"
    echo "replay: scripts/soak.sh --seed $seed --duration $duration -- ${sweep[*]}"
  } >"$dir/summary.txt"
  sed 's/^/soak: /' "$dir/summary.txt" >&2
}

# The complete lines of FILE (a killed writer may leave its last line without a newline).
complete_lines() {
  [ -s "$1" ] || return 0
  if [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ]; then cat "$1"; else head -n -1 "$1"; fi
}

# After every start: each complete line is JSON, the first is the header (the only one), and no
# key is written twice. Prints the episode count.
check_file() {  # FILE START
  local n keys headers
  complete_lines "$1" | jq -e . >/dev/null 2>&1 || [ ! -s "$1" ] || fail "start $2 left a line that is not JSON in $1"
  n=$(complete_lines "$1" | grep -c '"type":"episode"' || true)
  keys=$(complete_lines "$1" | jq -r 'select(.type=="episode") | .key' | sort -u | wc -l)
  headers=$(complete_lines "$1" | grep -c '"type":"header"' || true)
  ((n == keys)) || fail "start $2: $n episode lines but $keys distinct keys in $1"
  ((n == 0 && headers == 0)) || { ((headers == 1)) && [ "$(complete_lines "$1" | head -n 1 | jq -r .type)" = header ]; } ||
    fail "start $2: $headers header lines in $1, or not the first"
  echo "$n"
}

# One start of the sweep on FILE, stopped the KIND way. Sets rc (bench's exit status) and what.
start_once() {  # FILE KIND LOG
  local file=$1 kind=$2 log=$3 size delay limit pages
  size=$(stat -c %s "$file" 2>/dev/null || echo 0)
  rc=0
  case "$kind" in
    sigkill | sigterm)
      rnd
      delay=$(awk -v r="$r" -v m="$max_delay" 'BEGIN {printf "%.3f", r / 2147483648 * m}')
      what="delay ${delay}s"
      "$ddpnav" bench "${sweep[@]}" --out "$file" 2>"$log" &
      bench_pid=$!
      sleep "$delay"
      kill -s "${kind#sig}" "$bench_pid" 2>/dev/null || true
      wait "$bench_pid" 2>/dev/null || rc=$?
      ;;
    fsize)
      rnd
      limit=$((size + 1 + r % (size ? 3 * line_bytes : header_bytes + 3 * line_bytes)))
      what="limit ${limit}B (file ${size}B)"
      prlimit --fsize="$limit" "$ddpnav" bench "${sweep[@]}" --out "$file" 2>"$log" &
      bench_pid=$!
      wait "$bench_pid" 2>/dev/null || rc=$?
      ;;
    enospc)
      rnd
      # At least the file's own pages, and at most one more (up to 8 KiB free: a few episodes).
      pages=$(((size + 4095) / 4096 + r % (size ? 2 : (header_bytes + 4095) / 4096 + 2)))
      ((pages >= 1)) || pages=1  # size=0 would mean no limit
      what="tmpfs ${pages} pages (file ${size}B)"
      # The file goes onto a tmpfs of its own in a private mount namespace and comes back after.
      unshare "${unshare_args[@]}" bash -c '
        mnt=$1 file=$2 pages=$3 log=$4; shift 4
        mount -t tmpfs -o size=$((pages * 4096)) tmpfs "$mnt" || exit 90
        if [ -f "$file" ]; then cp "$file" "$mnt/sweep.jsonl" || exit 91; fi
        rc=0; "$@" --out "$mnt/sweep.jsonl" 2>"$log" || rc=$?
        if [ -f "$mnt/sweep.jsonl" ]; then cp "$mnt/sweep.jsonl" "$file.back" && mv "$file.back" "$file" || exit 92; fi
        exit $rc' soak-enospc "$dir/mnt" "$file" "$pages" "$log" "$ddpnav" bench "${sweep[@]}" &
      bench_pid=$!
      wait "$bench_pid" 2>/dev/null || rc=$?
      ((rc < 90 || rc > 92)) || fail "the tmpfs for start $starts could not be set up (exit $rc)"
      ;;
  esac
  bench_pid=""
  case "$kind:$rc" in
    *:0 | sigkill:137 | sigterm:130 | sigterm:143) ;;
    fsize:2 | enospc:2)
      grep -q "write failed: $([ "$kind" = fsize ] && echo 'File too large' || echo 'No space left on device')" "$log" ||
        fail "start $starts ($kind) exited 2 but not for the full file: $(tail -2 "$log")"
      # bench cuts a line the disk refused back off: the file ends on a whole line.
      [ ! -s "$file" ] || [ "$(tail -c 1 "$file" | od -An -c | tr -d ' ')" = '\n' ] ||
        fail "start $starts ($kind) left a fragment of a line at the end of $file"
      ;;
    *) fail "start $starts ($kind, $what) exited $rc: $(tail -3 "$log")" ;;
  esac
}

run_round() {
  local file="$dir/round_$rounds.jsonl" log kind before after n=0 count
  rm -f "$file"
  while true; do
    starts=$((starts + 1)) n=$((n + 1))
    ((n <= 20 * planned + 50)) || fail "round $rounds made no progress in $n starts"
    rnd
    kind=${kinds[r % ${#kinds[@]}]}
    log="$dir/logs/start_$starts.log"
    before=$(check_file "$file" "$((starts - 1))")
    [ -s "$file" ] && resumes=$((resumes + 1))
    start_once "$file" "$kind" "$log"
    after=$(check_file "$file" "$starts")
    ((after >= before)) || fail "start $starts ($kind) lost episodes: $before before, $after after"
    echo "round $rounds start $starts $kind $what: exit $rc, episodes $before -> $after" >>"$dir/starts.log"
    kills[$kind]=$((kills[$kind] + 1))
    ((rc == 0)) && break
    effective[$kind]=$((effective[$kind] + 1))
  done
  "$ddpnav" report "$file" --require-complete >/dev/null 2>"$dir/logs/report_$rounds.err" ||
    fail "round $rounds: report --require-complete failed: $(tail -2 "$dir/logs/report_$rounds.err")"
  [ "$(tail -c 1 "$file" | od -An -c | tr -d ' ')" = '\n' ] || fail "round $rounds: $file ends in a partial line"
  count=$(check_file "$file" end)
  ((count == planned)) || fail "round $rounds: $count distinct episodes, $planned planned"
  same_episodes "$reference" "$file"
  checked=$((checked + 1))
  note "round $rounds: complete after $n starts ($((n - 1)) interrupted), equal to the reference"
  rm -f "$file" "$dir"/logs/start_*.log
}

while true; do
  rounds=$((rounds + 1))
  run_round
  (($(date +%s) - t_begin < duration)) || break
done
write_summary PASS
