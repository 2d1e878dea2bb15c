#!/bin/bash
# Run the Yade polyhedron hopper once and print one machine-readable line:
#   yade threads=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb=Z ...
#
# usage: run_yade_polyhedra.sh CSV STEPS DT THREADS
#   CSV      bodies CSV from vtu_polyhedra.py (a polydem frame of polyhedra: world vertices, velocities, time)
#   STEPS    time steps to run (timed; one warm-up step before them is not)
#   DT       time step, s (polydem's for the shape: time.dt = auto, 3.55872e-06 s for ps3 cubes)
#   THREADS  OpenMP threads (yade -jTHREADS)
# Environment: YADE (binary, default `yade`), YADE_ARGS (extra polyhedron_hopper.py options, e.g.
#   "--verlet 0.0005" or "--report-every 0.001"), LOGDIR (where the screen output and GNU time's record go;
#   default a new directory under /tmp).
# The line is polyhedron_hopper.py's, with GNU time's view of the whole process appended:
#   time_rss_mb (peak RSS, %M / 1024), time_cpu_s (user + system), time_wall_s (start-up and set-up included).
set -euo pipefail

if [ $# -ne 4 ]; then
  echo "usage: $0 CSV STEPS DT THREADS" >&2
  exit 2
fi
csv=$1
steps=$2
dt=$3
threads=$4
here=$(cd "$(dirname "$0")" && pwd)
bin=${YADE:-yade}
command -v "$bin" >/dev/null || { echo "$0: $bin not found (apt-get install yade)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "$0: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[ -f "$csv" ] || { echo "$0: $csv not found" >&2; exit 2; }
logdir=${LOGDIR:-$(mktemp -d /tmp/yade_poly.XXXXXX)}
mkdir -p "$logdir"
screen=$logdir/screen.$threads.txt

# -n: no GUI; -x: exit when the script ends; -jN: OpenMP threads. Everything after the script goes to
# the script's sys.argv. OMP_NUM_THREADS is set as well so nothing else picks a different count.
# shellcheck disable=SC2086  # YADE_ARGS: split on purpose
OMP_NUM_THREADS=$threads /usr/bin/time -f '%M %U %S %e' -o "$logdir/time.$threads" \
  "$bin" -n -j"$threads" -x "$here/polyhedron_hopper.py" "$csv" --steps "$steps" --dt "$dt" ${YADE_ARGS:-} \
  >"$screen" 2>&1 || { echo "$0: yade failed, see $screen" >&2; tail -20 "$screen" >&2; exit 1; }

line=$(grep '^yade threads=' "$screen" | tail -1 || true)
[ -n "$line" ] || { echo "$0: no result line in $screen" >&2; tail -20 "$screen" >&2; exit 1; }
# The per-contact warning of Polyhedra_support.cpp should be silenced by the script; say so if it was not
nwarn=$(grep -c 'Unhandled switch case' "$screen" || true)
[ "$nwarn" = 0 ] || echo "$0: warning: $nwarn 'Unhandled switch case' lines in $screen (log level not raised?)" >&2
read -r rss_kb user_s sys_s wall_s < <(grep -v '^Command' "$logdir/time.$threads" | tail -1)
extra=$(/usr/bin/python3 -c 'import sys; k,u,s,e=map(float,sys.argv[1:]); print("time_rss_mb=%.1f time_cpu_s=%.1f time_wall_s=%.1f" % (k/1024, u+s, e))' \
  "$rss_kb" "$user_s" "$sys_s" "$wall_s")
echo "$line $extra"
grep '^yade_report' "$screen" >&2 || true
echo "$0: log in $screen" >&2
