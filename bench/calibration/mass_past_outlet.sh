#!/bin/sh
# When the flow passes the chute outlet, share by share (scenes/CALIBRATION.md, "The front and the bulk"):
# for each lab run file, the first high-speed frame (179 Hz) at which each given share of the debris mass lies
# beyond the outlet (centre x > the run's outlet_x). The report's time_enter_valley_s is the 1% share watched
# on every step, its time_half_past_outlet_s the 50% share from the regular frames; this reads the denser
# frames for any share. Reads the run files with h5dump (Debian's hdf5-tools).
#
#   bench/calibration/mass_past_outlet.sh "0.01 0.05 0.1 0.25 0.5" RUN.h5 [RUN.h5 ...]
#
# Prints one line a run: its file, then share:time for each share reached, in the order given (ascending).
set -eu
shares=$1
shift
# The values of one dataset (or a hyperslab of it: extra h5dump options), one a line.
values() {
  file=$1 dataset=$2
  shift 2
  h5dump -d "$dataset" "$@" -y -w 0 "$file" |
    awk '/^ *DATA [{]/ { inside = 1; next } inside && /^ *[}]/ { exit } inside { gsub(/,/, " "); print }' |
    tr -s ' ' '\n' | grep -v '^$'
}
for run in "$@"; do
  outlet_x=$(values "$run" /parameters/outlet_x)
  radii=$(mktemp)
  values "$run" /particles/radius > "$radii"
  count=$(wc -l < "$radii")
  line=$run
  remaining=$shares
  frame=0
  for time in $(values "$run" /frames/highspeed/time); do
    [ -z "$remaining" ] && break
    share=$(values "$run" /frames/highspeed/position -s "$frame,0,0" -c "1,$count,1" |
      awk -v outlet_x="$outlet_x" 'NR == FNR { mass[FNR] = $1 * $1 * $1; next }
        { total += mass[FNR]; if ($1 > outlet_x) beyond += mass[FNR] }
        END { print beyond / total }' "$radii" -)
    while [ -n "$remaining" ]; do
      next_share=${remaining%% *}
      awk -v s="$share" -v p="$next_share" 'BEGIN { exit !(s >= p) }' || break
      line="$line $next_share:$time"
      case "$remaining" in *" "*) remaining=${remaining#* } ;; *) remaining= ;; esac
    done
    frame=$((frame + 1))
  done
  rm -f "$radii"
  echo "$line"
done
