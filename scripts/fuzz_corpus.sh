#!/usr/bin/env bash
# Writes the seed corpora and generated dictionaries of the fuzz targets into DIR (default
# build-asan/fuzz-seeds), from the BARN data in ../shared/barn (or $DDPNAV_BARN_DIR) and the shipped
# configuration. Nothing here is copied into the repository: the seeds are generated per build.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build-asan/fuzz-seeds}
barn=${DDPNAV_BARN_DIR:-../shared/barn}
rm -rf "$out"
mkdir -p "$out"/{barn_text_world,gazebo_world,npy_path,config,sweep_jsonl}
worlds=(0 1 50 150 299)

# BARN text world: world text, "%%", path text (the target's input format); one seed without a path.
have_barn=0
for n in "${worlds[@]}"; do
  w="$barn/worlds/world_$n.txt" p="$barn/paths/path_$n.txt"
  [ -f "$w" ] && [ -f "$p" ] || continue
  have_barn=1
  { cat "$w"; printf '%%%%\n'; cat "$p"; } >"$out/barn_text_world/world_$n"
done
printf -- '-0.075 0.075 0.075 C -1 -1\n-0.9 6.0 0.075 O 5 6\n' >"$out/barn_text_world/tiny"

# Gazebo SDF: the cylinders of a BARN world as compact models (the loader's elements only), the
# first few also under <state>, so seeds stay a few kB rather than the 440 kB originals.
sdf_from_text() {
  awk -v limit="$2" 'BEGIN { print "<sdf version=\"1.6\"><world name=\"default\">" }
    /^[^#]/ && NF == 6 && n < limit {
      printf "<model name=\"c%d\"><static>1</static><pose frame=\"\">%s %s 0 0 0 0</pose><link name=\"link\">", n, $1, $2
      printf "<collision name=\"collision\"><geometry><cylinder><radius>%s</radius><length>1</length></cylinder></geometry></collision></link></model>\n", $3
      x[n] = $1; y[n] = $2; n++ }
    END { print "<state world_name=\"default\">"
      for (i = 0; i < n && i < 3; i++) printf "<model name=\"c%d\"><pose frame=\"\">%s %s 0 0 -0 0</pose></model>\n", i, x[i], y[i]
      print "</state></world></sdf>" }' "$1"
}
for n in "${worlds[@]}"; do
  [ -f "$barn/worlds/world_$n.txt" ] && sdf_from_text "$barn/worlds/world_$n.txt" 40 >"$out/gazebo_world/world_$n"
done
printf '%s\n' '<sdf version="1.6"><world name="default"><model name="a"><pose>-1 6 0 0 0 0.5</pose><link name="l"><pose>0.1 0 0 0 0 0</pose><collision name="c"><pose>0 0.1 0 0 0 0</pose><geometry><cylinder><radius>0.2</radius></cylinder></geometry></collision></link></model></world></sdf>' \
  >"$out/gazebo_world/tiny"

# NPY paths: BARN's own files.
for f in "$barn"/gazebo/path_files/*.npy; do [ -f "$f" ] && cp "$f" "$out/npy_path/"; done

# Config: a byte choosing the file (the target sorts the shipped stems), the file, then overrides.
i=0
for f in $(find config -name '*.yaml' | LC_ALL=C sort); do
  stem=$(echo "${f#config/}" | sed 's/\.yaml$//; s|/|_|g')
  { printf "\\$(printf '%03o' "$i")"; cat "$f"; } >"$out/config/$stem"
  { printf "\\$(printf '%03o' "$i")"; cat "$f"; printf '%%%%\nddp.schedule.exponent=1.4\nrobot.limits.max_linear_velocity=1.5\n'; } \
    >"$out/config/$stem-set"
  i=$((i + 1))
done
# Its dictionary: every key of the shipped files and YAML's syntax.
{
  for tok in ': ' '- ' '? ' '{' '}' '[' ']' ', ' '&a ' '*a' '!!str ' '---' '...' '.nan' '.inf' '-.inf' 'true' 'false' \
    'null' '~' '"' "'" '|' '>' '#' '%%' '=' '1e308' '-0'; do printf '"%s"\n' "${tok//\"/\\\"}"; done
  grep -rhoE '^ *[a-z_][a-z_0-9]*:' --include='*.yaml' config | sed -E 's/^ *//; s/:$//' | sort -u | sed 's/.*/"&"/'
  ls config/*.yaml | xargs -n1 basename | sed 's/\.yaml$//; s/.*/"&."/'
} >"$out/config.dict"

# Sweep JSONL: a header and episodes of our own in the bench's layout.
header='{"type":"header","format":1,"version":"0.1.0","config":{"ddp.yaml":{"schedule":{"exponent":1.7}}},"config_hash":"0123abcd","sweep":{"shard":"1/1","missing_worlds":[]}}'
episode() {
  printf '{"type":"episode","key":"%s|%s|%s|0|1","world":"%s","planner":"%s","max_speed":%s,"seed":1,"trial":0,"status":"%s","time":%s,"optimal_time":6.1,"score":%s,"cycles":300,"plan_ms_median":1.2,"plan_ms_max":4.0,"config_hash":"0123abcd","timing":{"wall_s":2.5,"finished_unix":1700000000.5,"session":1700000000.0,"host":"h"}}\n' \
    "$1" "$2" "$3" "$1" "$2" "$3" "$4" "$5" "$6"
}
{ echo "$header"; episode gen:1 dwa 1.00 success 12.5 0.25; episode gen:1 ddp 1.50 collision 3.1 0; } >"$out/sweep_jsonl/two"
{ echo "$header"; episode barn:0 mppi 2.00 timeout 100 0; printf '{"type":"episode","key":"partial'; } >"$out/sweep_jsonl/partial"
echo "fuzz_corpus: seeds in $out$([ $have_barn = 1 ] || echo ' (no BARN data found: our own seeds only)')"
