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
# A BARN world to success through the action interface (the simulator node is the robot).
rostest ddpnav world_success.test
# The harness mirrored: the last line is JSON with a status.
line="$(scripts/ros_barn.sh --world barn:0 --planner ddp --max-speed 1.5 | tail -n 1)"
echo "ros_barn.sh: $line"
/usr/bin/python3 -c 'import json, sys; r = json.loads(sys.argv[1]); assert r["status"] in ("success", "collision", "timeout"), r' "$line"
echo "ros_test: passed in $(( $(date +%s) - start )) s"
