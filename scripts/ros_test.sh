#!/usr/bin/env bash
# The ROS 1 stage of the test suite (called by scripts/test.sh): ddpnav_node and ddpnav_sim_node in
# real ROS graphs (rostest starts a private master per test file), then one BARN episode through
# scripts/ros_barn.sh. Skipped, with a message, where ROS 1 was not found at build time.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ros_env.sh
if [ ! -x build/ros_package/ddpnav/ddpnav_node ]; then
  echo "ros_test: ROS 1 parts not built (pkg-config found no ROS 1): skipped"
  exit 0
fi
start=$(date +%s)
# (Without --text: with it, rostest exits 0 even when a test fails.)
# Preempt, stale odometry, NaN/inf ranges, a goal in an unknown frame (the test is the robot).
rostest ddpnav node_io.test
# BARN worlds through the action interface (the simulator node is the robot): the verdict must be
# `ddpnav run`'s for the same episode, under the default (gazebo), field and ideal plant profiles.
rostest ddpnav world_match.test
rostest ddpnav world_match.test world:=barn:6 planner:=dwa plant:=field
rostest ddpnav world_match.test world:=barn:12 planner:=ddp plant:=ideal
# An episode in which the navigator's back-up recovery drives (two back-ups, then success in 37.4 s).
rostest ddpnav world_match.test world:=barn:111 planner:=dwa-ddp plant:=field max_speed:=1.0
# The harness mirrored: the last line is JSON with a status; the client judges the ground truth, so
# its verdict is the simulator's, its time within 0.15 s (it sees the truth at the 20 Hz cycles).
line="$(scripts/ros_barn.sh --world barn:0 --planner ddp --max-speed 1.5 | tail -n 1)"
echo "ros_barn.sh: $line"
/usr/bin/python3 -c 'import json, sys; r = json.loads(sys.argv[1]); e = r["episode"]
assert r["status"] in ("success", "collision", "timeout"), r
assert r["status"] == e["status"] and abs(r["time"] - e["time"]) <= 0.15 + 1e-9, r' "$line"
# A bad parameter: one line naming it on stderr, exit status 2 (as the CLI and the YAML files).
set +e
err="$(scripts/ros_barn.sh --world barn:0 --planner teb --max-speed 1.5 2>&1 >/dev/null)"; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "teb" <<<"$err" || { echo "ros_test: planner teb gave exit $rc: $err" >&2; exit 1; }
echo "ros_test: an unknown planner is refused with exit status 2: $(tail -n 1 <<<"$err")"
echo "ros_test: passed in $(( $(date +%s) - start )) s"
