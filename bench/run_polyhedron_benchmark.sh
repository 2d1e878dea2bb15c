#!/usr/bin/env bash
# Polyhedron benchmark of issue 4: particle-steps per second of the design-1 fill with PS1, PS2, PS3 (cube)
# at 1 and 2 threads, and the cost per polyhedron contact per step (goal: at most 1 us per cube-cube
# contact per step). The Yade reference for the cubes is bench/yade/run_yade_polyhedra.sh.
#
# usage: bench/run_polyhedron_benchmark.sh [END_TIME_S] [FILL_MASS_KG] [SHAPES] [THREADS]
#   END_TIME_S    simulated time from t = 0 (default 0.3 s: the fall and the first impacts; 0.95 s is the
#                 settled bed just before the gate opens)
#   FILL_MASS_KG  fill.mass (default 4), or "design": 15 kg (PS1 2228 bodies, PS2 3032, PS3 5251; the cubes
#                 need fill.spacing_factor = 1.02, which the script then sets for ps3).
#   SHAPES        default "ps1 ps2 ps3"
#   THREADS       default "1 2"
# Environment: BENCH (default ./build/bench/bench-sphere-hopper; e.g. ./build-bench/bench/bench-sphere-hopper).
#
# Per case it prints the shape, the fill mass, the 1-minute load average before the run, and then
# bench-sphere-hopper's result line and its "polyhedra ..." line: pair_contacts_per_body_step (touching
# polyhedron pairs), ns_per_pair_contact (the polyhedron stage time over the touching pairs: common-plane
# searches of the non-touching pairs in the neighbour list included) and the wall figures. If the binary
# predates that line, only the stage profile's polyhedron time is printed.
set -euo pipefail
cd "$(dirname "$0")/.."
end_time=${1:-0.3}
fill=${2:-4}
shapes=${3:-ps1 ps2 ps3}
threads_list=${4:-1 2}
bench=${BENCH:-./build/bench/bench-sphere-hopper}
[ -x "$bench" ] || { echo "$0: $bench not found (build bench-sphere-hopper, or set BENCH)" >&2; exit 2; }
echo "# design-1 polyhedron fill, end time $end_time s, fill $fill kg, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for shape in $shapes; do
  mass=$fill
  extra=()
  if [ "$fill" = design ]; then
    mass=15
    if [ "$shape" = ps3 ]; then extra=(--set fill.spacing_factor=1.02); fi
  fi
  for threads in $threads_list; do
    load=$(cut -d' ' -f1 /proc/loadavg)
    out=$("$bench" --threads "$threads" --end-time "$end_time" --set particles.shape="$shape" --set time.dt=auto \
      --set fill.mass="$mass" "${extra[@]}")
    echo "$shape fill_kg=$mass load1_before=$load load1_after=$(cut -d' ' -f1 /proc/loadavg) $(echo "$out" | head -1)"
    poly=$(grep '^polyhedra ' <<<"$out" || true)
    [ -z "$poly" ] || echo "$shape $poly"
    echo "$shape profile: $(grep -E '^ +(polyhedron|polyhedron_wall|kick_drift|elements|neighbours|gather|kick|total) ' <<<"$out" \
      | awk '{printf "%s=%s ", $1, $2}')"
  done
done
