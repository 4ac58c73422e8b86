#!/usr/bin/env bash
# Issue 11's held-out comparison: every DDP variant beside its baseline on generated BARN-style
# worlds no planner was tuned on (gen:1001-1030 by default; the 240 shipped BARN worlds were all
# used for tuning), one trial, under one plant profile, then the Table I rows of that sweep.
#   PLANT=field SPEEDS=1.5,2.0 ./scripts/ddp_heldout.sh [extra bench options, e.g. --set ...]
# Environment: PLANT (gazebo), SPEEDS (2.0), WORLDS (gen:1001-1030), PLANNERS (the six),
# TAG (base; names the output), OUT (out/heldout), BIN (build/ddpnav), JOBS (1).
# Resumable: rerun the same command to finish an interrupted sweep.
set -euo pipefail
cd "$(dirname "$0")/.."
PLANT=${PLANT:-gazebo}
SPEEDS=${SPEEDS:-2.0}
WORLDS=${WORLDS:-gen:1001-1030}
PLANNERS=${PLANNERS:-dwa,dwa-ddp,mppi,mppi-ddp,log-mppi,log-mppi-ddp}
TAG=${TAG:-base}
OUT=${OUT:-out/heldout}
BIN=${BIN:-build/ddpnav}
JOBS=${JOBS:-1}
mkdir -p "$OUT"
file="$OUT/${PLANT}_${TAG}.jsonl"
nice -n 10 "$BIN" bench --worlds "$WORLDS" --planners "$PLANNERS" --speeds "$SPEEDS" --trials 1 \
  --jobs "$JOBS" --plant "$PLANT" --out "$file" "$@"
"$BIN" report "$file" | sed -n '/^## Table I/,/^## /p' | grep '^|'
