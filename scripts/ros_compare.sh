#!/usr/bin/env bash
# The ROS graph against `ddpnav run`: for each world x planner x plant profile, one episode through
# scripts/ros_barn.sh (simulator node, ddpnav_node, run.py's client) and the same episode with
# `ddpnav run` (same seed), printed as one Markdown table row each (docs/ROS.md, "Same run").
#   scripts/ros_compare.sh [--worlds "barn:0 barn:6"] [--planners "ddp dwa"] [--plants "gazebo ideal"]
set -euo pipefail
cd "$(dirname "$0")/.."
worlds="barn:0 barn:6 barn:12" planners="ddp dwa mppi" plants="ideal gazebo field"
while (($#)); do
  case "$1" in
    --worlds) worlds="${2:?}"; shift 2 ;;
    --planners) planners="${2:?}"; shift 2 ;;
    --plants) plants="${2:?}"; shift 2 ;;
    *) echo "usage: $0 [--worlds W...] [--planners P...] [--plants PROFILE...]" >&2; exit 2 ;;
  esac
done
echo "| world | planner | plant | ddpnav run | ROS sim verdict | ROS client | round trip ms (median / max) |"
echo "|---|---|---|---|---|---|---|"
for w in $worlds; do for p in $planners; do for plant in $plants; do
  run="$(build/ddpnav --barn-dir ../shared/barn --plant "$plant" run --world "$w" --planner "$p" --max-speed 1.5 --seed 1)"
  ros="$(scripts/ros_barn.sh --world "$w" --planner "$p" --max-speed 1.5 --seed 1 --plant "$plant" | tail -n 1)"
  /usr/bin/python3 - "$w" "$p" "$plant" "$run" "$ros" <<'PY'
import json, sys
w, p, plant, run, ros = sys.argv[1:4] + [json.loads(a) for a in sys.argv[4:6]]
e = ros["episode"]
cell = lambda r: "%s %.2f s, %d cycles, %.6f m" % (r["status"], r["time"], r["cycles"], r["distance"])
print("| %s | %s | %s | %s | %s | %s %.2f s, score %.4f | %.2f / %.1f |" % (
    w, p, plant, cell(run), cell(e), ros["status"], ros["time"], ros["score"],
    e["round_trip_ms_median"], e["round_trip_ms_max"]))
PY
done; done; done
