#!/usr/bin/env bash
# One BARN episode through ROS 1, the harness mirrored: ddpnav_sim_node (world, sim time, lock-step),
# ddpnav_node (move_base action server) and barn_client.py (run.py's rules), on a private master.
#   scripts/ros_barn.sh --world barn:0 --planner ddp --max-speed 1.5 [--seed 1] [--plant PROFILE]
# The last line printed is the client's JSON (world, planner, max_speed, status, time, optimal_time,
# score, and "episode": the simulator's own verdict). Exit 0 when the episode ran, whatever its
# status; 2 for bad arguments; 1 when it could not run (the log's tail goes to stderr).
set -euo pipefail
cd "$(dirname "$0")/.."

world=barn:0 planner=ddp max_speed=1.5 seed=1 plant=default
usage() { echo "usage: $0 --world W --planner P --max-speed V [--seed S] [--plant PROFILE]" >&2; exit 2; }
while (($#)); do
  case "$1" in
    --world) world="${2:?}"; shift 2 ;;
    --planner) planner="${2:?}"; shift 2 ;;
    --max-speed) max_speed="${2:?}"; shift 2 ;;
    --seed) seed="${2:?}"; shift 2 ;;
    --plant) plant="${2:?}"; shift 2 ;;
    *) echo "ros_barn.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$max_speed" =~ ^[0-9]*\.?[0-9]+$ ]] || { echo "ros_barn.sh: --max-speed '$max_speed' is not a number in (0, 2]" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "ros_barn.sh: --seed '$seed' is not an integer >= 0" >&2; exit 2; }

source scripts/ros_env.sh
if [ ! -x build/ros_package/ddpnav/ddpnav_node ]; then
  echo "ros_barn.sh: build/ros_package/ddpnav/ddpnav_node missing: build with ROS 1 installed (scripts/setup.sh, then scripts/build.sh)" >&2
  exit 1
fi
log="$ROS_HOME/ros_barn_$$.log"
ros_start_master
launch_pid=""
cleanup() { ros_stop ${launch_pid:+"$launch_pid"} "$ros_master_pid"; }
trap cleanup EXIT
roslaunch ddpnav barn.launch world:="$world" planner:="$planner" max_speed:="$max_speed" seed:="$seed" \
  plant:="$plant" >"$log" 2>&1 &
launch_pid=$!
wait "$launch_pid" || true
launch_pid=""
result="$(grep -E '^\{"world"' "$log" | tail -n 1 || true)"
if [ -z "$result" ]; then
  echo "ros_barn.sh: the episode did not run; the end of $log:" >&2
  tail -n 20 "$log" >&2
  # A node that refused its parameters exits 2 with a one-line reason: pass both on.
  if grep -qE '^ddpnav_(sim_)?node: ' "$log"; then grep -E '^ddpnav_(sim_)?node: ' "$log" | head -n 1 >&2; exit 2; fi
  exit 1
fi
echo "$result"
