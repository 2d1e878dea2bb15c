#!/usr/bin/env bash
# study/flow_stop_replay.py against the solver's own flow stop: 1.5 kg of spheres in design 1 behind an
# orifice narrower than a sphere (nothing can leave), frames every 0.01 s. The solver stops the run at the
# first mass record where the bed is still; its last frame is that record, and the frame one idle time
# before it exists, so the replay must find the criterion first holding at that same time, with the same
# mass in the hopper. A replay that misreads the frames (ids, centres, the discharged) finds it never or
# elsewhere.
#
# usage: flow_stop_replay_test.sh SOURCE_DIR SOLVER PVPYTHON WORK_DIR
set -euo pipefail
source_dir=$1 solver=$2 pvpython=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
sets=()
for o in fill.mass=1.5 hopper.orifice_side=0.02 hopper.gate_open_start=0.35 hopper.gate_open_end=0.4 \
         stop.margin=0.3 stop.idle_time=0.2 output.frame_interval=0.01; do
  sets+=(--set "$o")
done
"$solver" "$source_dir/hoppers/design1.cfg" "${sets[@]}" --end-time 2 --out "$work/run" > "$work/solve.log" 2>&1 \
  || { cat "$work/solve.log"; exit 1; }
read -r reason stop_time mass < <(python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
print(j["stop"]["reason"], "%.3f" % j["stop"]["time_s"], "%.4f" % j["mass_in_hopper_kg"])' "$work/run/run.json")
[ "$reason" = flow_stopped ] || { echo "the run did not stop by the flow stop ($reason)"; exit 1; }
line=$("$pvpython" "$source_dir/study/flow_stop_replay.py" "$work/run" 2>&1 | grep '^run:' || true)
echo "solver: flow stop at $stop_time s, $mass kg; replay: $line"
expected="run: holds at $stop_time s ($mass kg in the hopper;"
case "$line" in
  "$expected"*) echo "ok" ;;
  *) echo "expected the replay to begin with: $expected"; exit 1 ;;
esac
