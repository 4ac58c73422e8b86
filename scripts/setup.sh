#!/usr/bin/env bash
# Installs every build and test dependency of ddpnav from Debian packages.
# Idempotent: packages already present are left alone, so CI and a fresh machine run the same script.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libtinyxml2-dev libcairo2-dev
  libpcg-cpp-dev
  libode-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  parallel
  python3                                 # the FunctionLengths test (scripts/function_lengths.py)
  slurmctld slurmd slurm-client munge jq  # tests/scaleout: a private one-node Slurm cluster
  openssh-server openssh-client           # tests/scaleout: GNU parallel to a host over ssh
  clang-14 libclang-rt-14-dev             # scripts/sanitize.sh, scripts/fuzz.sh: ASan + UBSan, libFuzzer
)
# ROS 1 from Debian (roscpp, actionlib, messages, roslaunch/rostest, rospy) for ros/: the node, the
# simulator node and their tests (docs/ROS.md). No Gazebo or move_base: Debian has neither.
packages+=(
  libroscpp-dev libactionlib-dev libmove-base-msgs-dev libsensor-msgs-dev libnav-msgs-dev
  libgeometry-msgs-dev libvisualization-msgs-dev libtf2-ros-dev libros-rosgraph-msgs-dev libstd-msgs-dev
  libdiagnostic-msgs-dev
  ros-core python3-roslaunch python3-rostest python3-rospy python3-actionlib python3-move-base-msgs
  python3-nav-msgs python3-geometry-msgs python3-sensor-msgs python3-std-msgs python3-rosgraph-msgs
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: all ${#packages[@]} packages present"
