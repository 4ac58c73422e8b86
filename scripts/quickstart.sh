#!/usr/bin/env bash
# The main job on a fresh machine: set up, build, navigate 20 generated BARN-style worlds with the DDP
# system and DWA at 1.5 m/s, and write the table, the HTML report and pictures under out/quickstart/.
# With a BARN copy: BARN_DIR=/path/to/barn ./scripts/quickstart.sh runs barn:0-299 instead.
# PLANT=NAME picks the plant profile (ideal, gazebo (default), field, ode; docs/PLANT.md).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
out=out/quickstart
mkdir -p "$out"
if [ -n "${BARN_DIR:-}" ]; then
  worlds="barn:0-299"
  barn=(--barn-dir "$BARN_DIR")
  skip=(--skip-missing-worlds)
else
  worlds="gen:1-20"
  barn=()
  skip=()
fi
plant=(--plant "${PLANT:-gazebo}")
./build/ddpnav bench "${barn[@]}" "${plant[@]}" --worlds "$worlds" "${skip[@]}" --planners ddp,dwa --speeds 1.5 --jobs "$(nproc)" \
  --out "$out/episodes.jsonl" --render-dir "$out/pictures" --render-failures
./build/ddpnav run "${barn[@]}" "${plant[@]}" --world "${worlds%%-*}" --planner ddp --max-speed 1.5 --seed 1 \
  --render "$out/ddp_first_world.png" --render-cycles 20,60 > "$out/ddp_first_world.json"
./build/ddpnav report "$out/episodes.jsonl" --markdown "$out/report.md" --html "$out/report.html"
cat "$out/report.md"
echo "pictures: $out/ddp_first_world.png and $out/pictures/ (failed episodes); report: $out/report.html"
