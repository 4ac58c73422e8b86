#!/usr/bin/python3
"""The BARN Challenge harness client, mirrored (the-barn-challenge run.py's rules, our own code).

Sends one move_base goal, (0, 10) in frame odom unless the simulator publishes another, and judges
the run from the simulator's ground truth and /collision as run.py does: the clock starts once the
robot is 0.1 m from its start, the run is checked every 0.1 s of sim time, success within 1 m of
the goal, any collision ends it, timeout 100 s after the clock starts; score = OT / clip(AT, 2 OT,
8 OT) on success, else 0. Prints one JSON line (the `ddpnav run` fields) and exits 0 once the run
is decided; exits 1 when it could not run (no action server, no ground truth).
It must run with /usr/bin/python3 (Debian's ROS Python), hence the shebang.
"""
import json
import math
import sys
import time as wall

import actionlib
import rospy
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool

POLL_PERIOD = 0.1       # s of sim time between checks (run.py)
MOTION_THRESHOLD = 0.1  # m from the start: the clock starts
GOAL_TOLERANCE = 1.0    # m
TIMEOUT = 100.0         # s from the clock start


class Judge:
    """run.py's rules applied to each ground-truth sample in time order (so it never lags the sim)."""

    def __init__(self, goal_world):
        self.goal = goal_world
        self.start = None
        self.start_time = None
        self.next_poll = None
        self.last_time = None
        self.collided = False
        self.status = None
        self.time = None

    def on_truth(self, msg):
        if self.status is not None:
            return
        t = msg.header.stamp.to_sec()
        p = (msg.pose.pose.position.x, msg.pose.pose.position.y)
        if self.start is None:
            self.start = p
        if self.start_time is None:
            if math.dist(p, self.start) > MOTION_THRESHOLD:
                # run.py keeps the time of the last sample before the robot had moved
                self.start_time = self.last_time if self.last_time is not None else t
                self.next_poll = self.start_time
            else:
                self.last_time = t
                return
        if self.collided:
            self.finish("collision", t)
        elif t + 1e-9 >= self.next_poll:
            self.next_poll += POLL_PERIOD * max(1, math.floor((t - self.next_poll) / POLL_PERIOD + 1e-9) + 1)
            if t - self.start_time >= TIMEOUT - 1e-9:
                self.finish("timeout", t)
            elif math.dist(p, self.goal) <= GOAL_TOLERANCE:
                self.finish("success", t)

    def on_collision(self, msg):
        if msg.data and self.status is None:
            self.collided = True

    def finish(self, status, t):
        self.status = status
        self.time = t - (self.start_time if self.start_time is not None else t)


def score(status, time, optimal_time):
    if status != "success":
        return 0.0
    return optimal_time / min(max(time, 2.0 * optimal_time), 8.0 * optimal_time)


def main():
    rospy.init_node("barn_client")
    sim = rospy.get_param("~sim", "/ddpnav_sim")
    wall_limit = rospy.get_param("~wall_timeout", 600.0)
    try:
        optimal_time = float(rospy.get_param(sim + "/optimal_time"))
        gx, gy = rospy.get_param(sim + "/goal_in_odom", [0.0, 10.0])
    except KeyError as e:
        print("barn_client: the simulator did not publish %s" % e, file=sys.stderr)
        return 1
    first = rospy.wait_for_message(sim + "/ground_truth", Odometry, timeout=wall_limit)
    # odom starts at the robot's start position, axes aligned with the world's (as in BARN)
    goal_world = (first.pose.pose.position.x + gx, first.pose.pose.position.y + gy)
    judge = Judge(goal_world)
    rospy.Subscriber(sim + "/ground_truth", Odometry, judge.on_truth, queue_size=100000)
    rospy.Subscriber("collision", Bool, judge.on_collision, queue_size=10)

    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    if not client.wait_for_server(rospy.Duration(30.0)):
        print("barn_client: no move_base action server", file=sys.stderr)
        return 1
    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = "odom"
    goal.target_pose.pose.position.x = gx
    goal.target_pose.pose.position.y = gy
    goal.target_pose.pose.orientation.w = 1.0
    client.send_goal(goal)

    give_up = wall.monotonic() + wall_limit  # sim time may stand still: wait on the wall clock
    while judge.status is None and not rospy.is_shutdown() and wall.monotonic() < give_up:
        wall.sleep(0.01)
    if judge.status is None:
        print("barn_client: no decision within %.0f s of wall time" % wall_limit, file=sys.stderr)
        return 1
    result = {
        "world": rospy.get_param(sim + "/world", ""),
        "planner": rospy.get_param("/ddpnav_node/planner", ""),
        "max_speed": rospy.get_param("/ddpnav_node/max_speed", 0.0),
        "status": judge.status,
        "time": round(judge.time, 6),
        "optimal_time": optimal_time,
        "score": score(judge.status, judge.time, optimal_time),
    }
    # the simulator's own verdict (ddpnav run's rules at the physics rate), for comparison
    wait_until = wall.monotonic() + 5.0
    while not rospy.has_param(sim + "/result") and wall.monotonic() < wait_until:
        wall.sleep(0.01)
    sim_result = rospy.get_param(sim + "/result", None)
    if sim_result:
        result["episode"] = sim_result
    print(json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
