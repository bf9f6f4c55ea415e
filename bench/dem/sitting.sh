#!/bin/bash
# One sitting against LIGGGHTS (bench/README.md, "Method"): ROUNDS rounds of the four runs on b2_44k and
# b1_100k (debrislab on one thread, LIGGGHTS on one rank, debrislab on two threads, LIGGGHTS on two ranks),
# one line a round and case with the particle-steps per second of each run and the two ratios.
# Usage: bench/dem/sitting.sh [ROUNDS [BENCH_DEM]]    (from the source tree; ../shared/peers beside it)
#   ROUNDS     default 5
#   BENCH_DEM  default build/release/bench/dem/bench_dem; another build's binary times the engine before
# Needs the peers: apt-get install -y --no-install-recommends liggghts openmpi-bin
set -eu
here=$(cd "$(dirname "$0")/../.." && pwd)
peers=$here/../shared/peers
rounds=${1:-5}
bench=${2:-$here/build/release/bench/dem/bench_dem}
[ -x "$bench" ] || { echo "sitting.sh: no bench_dem at $bench: build the release first" >&2; exit 2; }
[ -x "$peers/run-peer.sh" ] || { echo "sitting.sh: no peers at $peers: ../shared/peers must sit beside the source tree" >&2; exit 2; }
export OMP_WAIT_POLICY=passive
rate() { sed -n 's/.*particle_steps_per_s=\([0-9.e+]*\).*/\1/p' | tail -1; }
echo "# $(uptime)"
echo "round case debrislab_1 liggghts_1 ratio_1 debrislab_2 liggghts_2 ratio_2 debrislab_2_over_1 (million particle-steps/s)"
for round in $(seq 1 "$rounds"); do
  for case in b2_44k b1_100k; do
    d1=$("$bench" --peers "$peers" --case $case --threads 1 | rate)
    l1=$("$peers/run-peer.sh" liggghts $case 1 | rate)
    d2=$("$bench" --peers "$peers" --case $case --threads 2 | rate)
    l2=$("$peers/run-peer.sh" liggghts $case 2 | rate)
    awk -v r=$round -v c=$case -v d1=$d1 -v l1=$l1 -v d2=$d2 -v l2=$l2 \
      'BEGIN { printf "%d %s %.3g %.3g %.2f %.3g %.3g %.2f %.2f\n", r, c, d1/1e6, l1/1e6, d1/l1, d2/1e6, l2/1e6, d2/l2, d2/d1 }'
  done
done
echo "# $(uptime)"
