#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds everything and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
./tests/scaleout/run.sh build/ddpnav
./scripts/soak.sh --duration 100
./scripts/ros_test.sh                 # ROS 1 graph tests (docs/ROS.md); skipped where ROS 1 is absent
./scripts/sanitize.sh                 # the whole suite again under ASan + UBSan (docs/ROBUSTNESS.md)
./scripts/fuzz.sh 60                  # each libFuzzer target for 60 s from its seed corpus
