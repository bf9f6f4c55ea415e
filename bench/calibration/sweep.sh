#!/bin/sh
# Rolling-resistance sweep for the calibration (scenes/CALIBRATION.md): runs a lab scene once per
# coefficient (ball-ball and ball-facet alike), reports each run, and prints the four calibration figures:
# the time the front enters the valley, the time accumulation completes, the share of the mass that left the
# chute lying inside the trench (between the crests and the end walls), and the share of the deposit's mass
# within 0.1 m of the end walls.
#
#   bench/calibration/sweep.sh DEBRISLAB SCENE.toml OUTDIR "0.1 0.2 0.3" [THREADS]
set -eu
debrislab=$1 scene=$2 out=$3 values=$4 threads=${5:-1}
mkdir -p "$out"
stem=$(basename "$scene" .toml)
printf '%-8s %-10s %-10s %-10s %-10s %-10s\n' rolling enter_s complete_s trench end_wall wall_s
for mu in $values; do
  variant="$out/${stem}_rr$mu.toml"
  # The scene with its [lab.rolling_friction] table replaced (the gradation curves stay those of scenes/).
  awk '/^\[lab.rolling_friction\]/{skip=1; next} /^\[/{skip=0} !skip' "$scene" > "$variant"
  printf '\n[lab.rolling_friction]\nball_ball = %s\nball_landslide = %s\nball_valley = %s\n' "$mu" "$mu" "$mu" >> "$variant"
  run="$out/${stem}_rr$mu.h5"
  start=$(date +%s)
  [ -f "$run" ] || "$debrislab" --threads "$threads" simulate "$variant" -o "$run" > "$out/${stem}_rr$mu.log" 2>&1
  wall=$(( $(date +%s) - start ))
  "$debrislab" report "$run" -o "$out/${stem}_rr$mu.report" > /dev/null
  csv="$out/${stem}_rr$mu.report/metrics.csv"
  value() { awk -F, -v id="$1" '$(NF-2) == id { print $NF }' "$csv"; }
  printf '%-8s %-10.3f %-10.3f %-10.3f %-10.4f %-10s\n' "$mu" "$(value time_enter_valley_s)" \
    "$(value time_accumulation_complete_s)" "$(value trench_mass_share)" "$(value end_wall_mass_share)" "$wall"
done
