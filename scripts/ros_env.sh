# Sourced by the ROS scripts: the environment for ROS 1 without catkin, on a private master.
# ROS_PACKAGE_PATH finds package "ddpnav" (build/ros_package/ddpnav: package.xml, nodes, launch
# files); ROS_HOME keeps logs in the build folder; the master listens on 127.0.0.1:$ROS_PORT only.
ddpnav_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ROS_PACKAGE_PATH="$ddpnav_root/build/ros_package${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
export ROS_HOME="$ddpnav_root/build/ros_home"
export ROS_HOSTNAME=127.0.0.1
export ROS_PORT="${ROS_PORT:-$((11400 + RANDOM % 500))}"
export ROS_MASTER_URI="http://127.0.0.1:$ROS_PORT"
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1
export PYTHONUNBUFFERED=1
# ROS's Python tools and rospy are Debian's: a python3 earlier on PATH must not shadow them.
export PATH="/usr/bin:$PATH"
mkdir -p "$ROS_HOME"

# ros_start_master: roscore on the private port; returns once it answers.
ros_start_master() {
  roscore -p "$ROS_PORT" >"$ROS_HOME/roscore.log" 2>&1 &
  ros_master_pid=$!
  for _ in $(seq 1 100); do
    rosparam get /rosdistro >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  echo "ros: the master on port $ROS_PORT did not start (see $ROS_HOME/roscore.log)" >&2
  return 1
}

# ros_stop PID...: SIGINT (roslaunch and roscore flush their logs), then SIGKILL after 5 s.
ros_stop() {
  local pid
  for pid in "$@"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "$@"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
}
