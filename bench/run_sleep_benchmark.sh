#!/usr/bin/env bash
# Sleeping (world.sleep, solver/DESIGN.md "Sleeping"): the same scene with sleep off and on, run
# alternately RUNS times each, with the median loop time and processor time of each, their ratio (off /
# on), the fraction of body-steps asleep and the mass discharged by the end time.
#
# usage: bench/run_sleep_benchmark.sh [SCENE] [END_TIME_S] [RUNS]   (defaults hoppers/design1.cfg 2.5 5)
# EXTRA adds --set options to both (e.g. "--set world.sleep_speed=0.01").
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-hoppers/design1.cfg}
end_time=${2:-2.5}
runs=${3:-5}
extra=${EXTRA:-}
bench=./build/bench/bench-sphere-hopper
echo "# $scene, end time $end_time s, $runs runs each, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) $extra"
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
field() { sed "s/.* $1=\([^ ]*\).*/\1/"; }
declare -A loop cpu line
for ((k = 0; k < runs; ++k)); do
  for sleep in off on; do
    out=$(mktemp)
    # shellcheck disable=SC2086
    /usr/bin/time -f "%U" -o "$out.time" "$bench" --scene "$scene" --end-time "$end_time" \
      --set world.sleep=$sleep $extra >"$out"
    loop[$sleep]+="$(head -1 "$out" | field loop_seconds) "
    cpu[$sleep]+="$(cat "$out.time") "
    line[$sleep]=$(head -1 "$out")
    rm -f "$out" "$out.time"
  done
done
for sleep in off on; do
  l=$(printf "%s\n" ${loop[$sleep]} | median) c=$(printf "%s\n" ${cpu[$sleep]} | median)
  echo "sleep=$sleep median_loop_s=$l median_cpu_s=$c asleep_fraction=$(echo "${line[$sleep]}" | field asleep_fraction) discharged_kg=$(echo "${line[$sleep]}" | field discharged_kg) hash=$(echo "${line[$sleep]}" | sed 's/.*hash=//')"
  eval "median_$sleep=$c"
done
echo "cpu ratio off/on: $(echo "$median_off / $median_on" | bc -l | cut -c1-5)"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
