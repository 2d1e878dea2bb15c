#!/usr/bin/env bash
# Cluster benchmark of issue 3: particle-steps per second of the design-1 fill with CLS1, CLS2, CLS3 at
# 1 and 2 threads, the cost per sub-sphere contact, and the sphere figure beside them.
#
# usage: bench/run_cluster_benchmark.sh [END_TIME_S]   (default 0.3 s: the fall and the first impacts)
#
# Against a baseline build (issue 9's ratios): BASE=/path/to/other/build RUNS=5 runs this build and the
# baseline's bench-sphere-hopper (THIS=/path/to/build for another than ./build) alternately, RUNS times each, and prints per shape and thread count the
# median loop time and processor time of each and their ratio (baseline / this). SHAPES, THREADS and
# EXTRA (more --set options, e.g. "--set fill.mass=3") narrow or change the runs; the state hashes of
# the two builds are printed so a pure speed-up can be seen to be one.
set -euo pipefail
cd "$(dirname "$0")/.."
end_time=${1:-0.3}
bench=${THIS:-./build}/bench/bench-sphere-hopper
shapes=${SHAPES:-sphere cls1 cls2 cls3}
threads_list=${THREADS:-1 2}
extra=${EXTRA:-}
echo "# design-1 fill, end time $end_time s, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) $extra"
if [ -z "${BASE:-}" ]; then
  for shape in $shapes; do
    for threads in $threads_list; do
      # shellcheck disable=SC2086
      line=$("$bench" --threads "$threads" --end-time "$end_time" --set particles.shape=$shape --set time.dt=auto $extra | head -1)
      echo "$shape $line"
    done
  done
  exit 0
fi
runs=${RUNS:-5}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# One run: "loop_seconds user_seconds hash".
one() {
  local binary=$1 shape=$2 threads=$3 out
  out=$(mktemp)
  # shellcheck disable=SC2086
  /usr/bin/time -f "%U" -o "$out.time" "$binary" --threads "$threads" --end-time "$end_time" \
    --set particles.shape="$shape" --set time.dt=auto $extra >"$out"
  echo "$(head -1 "$out" | sed 's/.*loop_seconds=\([^ ]*\).*/\1/') $(cat "$out.time") $(head -1 "$out" | sed 's/.*hash=//')"
  rm -f "$out" "$out.time"
}
printf "%-7s %7s %10s %10s %10s %10s %8s %8s  %s\n" shape threads base_loop this_loop base_cpu this_cpu loop_x cpu_x hashes
for shape in $shapes; do
  for threads in $threads_list; do
    base_loops=() this_loops=() base_cpus=() this_cpus=()
    for ((k = 0; k < runs; ++k)); do
      read -r l c hb < <(one "$BASE/bench/bench-sphere-hopper" "$shape" "$threads")
      base_loops+=("$l") base_cpus+=("$c")
      read -r l c ht < <(one "$bench" "$shape" "$threads")
      this_loops+=("$l") this_cpus+=("$c")
    done
    bl=$(printf "%s\n" "${base_loops[@]}" | median) tl=$(printf "%s\n" "${this_loops[@]}" | median)
    bc=$(printf "%s\n" "${base_cpus[@]}" | median) tc=$(printf "%s\n" "${this_cpus[@]}" | median)
    printf "%-7s %7s %10.2f %10.2f %10.2f %10.2f %8.2f %8.2f  %s %s\n" "$shape" "$threads" "$bl" "$tl" "$bc" "$tc" \
      "$(echo "$bl / $tl" | bc -l)" "$(echo "$bc / $tc" | bc -l)" "$hb" "$ht"
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
