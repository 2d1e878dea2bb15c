#!/bin/bash
# Run the Yade clump hopper once and print one machine-readable line:
#   yade threads=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb=Z ...
#
# usage: run_yade.sh CSV CLU STEPS DT THREADS
#   CSV      members CSV from vtu_state.py (exact polydem geometry, optional start time), or the bodies
#            CSV from bench-sphere-hopper --initial-csv
#   CLU      the cluster template (meshes/clsN.clu); '-' for a members CSV, which does not need it
#   STEPS    time steps to run
#   DT       time step, s (polydem's for the shape: 1e-5 for cls1/cls2, 3.55865e-6 for cls3)
#   THREADS  OpenMP threads (yade -jTHREADS)
# Environment: YADE (binary, default `yade`), YADE_ARGS (extra clump_hopper.py options, e.g.
#   "--verlet 0.0005" or "--report-every 0.01"), LOGDIR (where the screen output and GNU time's record
#   go; default a new directory under /tmp).
# The line is clump_hopper.py's, with GNU time's view of the whole process appended:
#   time_rss_mb (peak RSS, %M / 1024), time_cpu_s (user + system), time_wall_s (start-up and set-up included).
set -euo pipefail

if [ $# -ne 5 ]; then
  echo "usage: $0 CSV CLU STEPS DT THREADS" >&2
  exit 2
fi
csv=$1
clu=$2
steps=$3
dt=$4
threads=$5
here=$(cd "$(dirname "$0")" && pwd)
bin=${YADE:-yade}
command -v "$bin" >/dev/null || { echo "$0: $bin not found (apt-get install yade)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "$0: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }
[ -f "$csv" ] || { echo "$0: $csv not found" >&2; exit 2; }
if [ "$clu" = "-" ]; then clu=""; else [ -f "$clu" ] || { echo "$0: $clu not found" >&2; exit 2; }; fi
logdir=${LOGDIR:-$(mktemp -d /tmp/yade_run.XXXXXX)}
mkdir -p "$logdir"
screen=$logdir/screen.$threads.txt

# -n: no GUI; -x: exit when the script ends; -jN: OpenMP threads. Everything after the script goes to
# the script's sys.argv. OMP_NUM_THREADS is set as well so nothing else picks a different count.
# shellcheck disable=SC2086  # YADE_ARGS: split on purpose
OMP_NUM_THREADS=$threads /usr/bin/time -f '%M %U %S %e' -o "$logdir/time.$threads" \
  "$bin" -n -j"$threads" -x "$here/clump_hopper.py" "$csv" $clu --steps "$steps" --dt "$dt" ${YADE_ARGS:-} \
  >"$screen" 2>&1 || { echo "$0: yade failed, see $screen" >&2; tail -20 "$screen" >&2; exit 1; }

line=$(grep '^yade threads=' "$screen" | tail -1 || true)
[ -n "$line" ] || { echo "$0: no result line in $screen" >&2; tail -20 "$screen" >&2; exit 1; }
# GNU time writes "Command exited with non-zero status" first on failure: take the last line
read -r rss_kb user_s sys_s wall_s < <(grep -v '^Command' "$logdir/time.$threads" | tail -1)
extra=$(/usr/bin/python3 -c 'import sys; k,u,s,e=map(float,sys.argv[1:]); print("time_rss_mb=%.1f time_cpu_s=%.1f time_wall_s=%.1f" % (k/1024, u+s, e))' \
  "$rss_kb" "$user_s" "$sys_s" "$wall_s")
echo "$line $extra"
grep '^yade_report' "$screen" >&2 || true
echo "$0: log in $screen" >&2
