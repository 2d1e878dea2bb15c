#!/usr/bin/env bash
# The study workflow resumes a killed run from its checkpoint instead of from t = 0: the quick
# configuration's d1-sphere run, with a checkpoint every 256 steps, is killed together with snakemake
# (SIGKILL to the process group, as a power cut or a cluster's time limit would) once it has written a
# checkpoint; snakemake is run again (rerun-incomplete), the rule's study/solve_run.sh resumes the run,
# and it ends with the state hash of the same run made without the kill. Then a run whose checkpoint no
# longer fits (another override) starts again from t = 0 instead of failing.
#
# usage: study_resume_test.sh SOURCE_DIR SOLVER POST WORK_DIR
# (snakemake takes every word after --config as a value: the target comes first.)
set -euo pipefail
source_dir=$1 solver=$2 post=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
cd "$work"
common=(-s "$source_dir/study/Snakefile" --configfile "$source_dir/study/quick.yaml" --cores 1 --rerun-incomplete)
sets="set=[stop.margin=0.2, stop.idle_time=0.3, output.frame_interval=0.01, output.checkpoint_interval=1e-6]"
config() { printf '%s\n' --config "results=$work/$1" "solver=$solver" "post=$post" "only=[d1-sphere]" "$sets"; }
hash() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$1"; }
mapfile -t reference < <(config reference)
mapfile -t killed < <(config killed)

snakemake d1-sphere/run.json "${common[@]}" "${reference[@]}" > reference.log 2>&1 || { cat reference.log; exit 1; }

setsid snakemake d1-sphere/run.json "${common[@]}" "${killed[@]}" > killed.log 2>&1 &
group=$!
run=$work/killed/d1-sphere
for _ in $(seq 1200); do
  [ -s "$run/checkpoint.bin" ] && grep -q '"frames": [3-9]' "$run/run.json" 2>/dev/null && break
  sleep 0.05
done
kill -KILL -- "-$group"
wait "$group" 2>/dev/null || true
[ -s "$run/checkpoint.bin" ] || { echo "no checkpoint before the kill"; cat killed.log; exit 1; }
if grep -q '"status": "finished"' "$run/run.json" 2>/dev/null; then echo "the run finished before the kill"; exit 1; fi

cp -r "$run" "$work/killed-copy"

# A killed snakemake leaves its lock; --unlock is what its message tells the user to run.
snakemake "${common[@]}" "${killed[@]}" --unlock > unlock.log 2>&1 || { cat unlock.log; exit 1; }

snakemake d1-sphere/run.json "${common[@]}" "${killed[@]}" > again.log 2>&1 || { cat again.log "$work/killed/logs/d1-sphere.log"; exit 1; }
grep -q "holds a checkpoint: resuming it" "$work/killed/logs/d1-sphere.log" ||
  { echo "the run was not resumed"; cat "$work/killed/logs/d1-sphere.log"; exit 1; }
python3 - "$run/run.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["status"] == "finished", j["status"]
assert j["resumed"]["count"] == 1 and j["resumed"]["from_step"] > 0, j.get("resumed")
PY
[ "$(hash "$run/run.json")" = "$(hash "$work/reference/d1-sphere/run.json")" ] ||
  { echo "resumed $(hash "$run/run.json") != uninterrupted $(hash "$work/reference/d1-sphere/run.json")"; exit 1; }
cmp "$run/mass.csv" "$work/reference/d1-sphere/mass.csv" || { echo "mass.csv differs"; exit 1; }
cmp "$run/run.pvd" "$work/reference/d1-sphere/run.pvd" || { echo "run.pvd differs"; exit 1; }

# The rule's command with other overrides than the checkpoint's: refused, reported, started again.
bash "$source_dir/study/solve_run.sh" "$solver" "$source_dir/hoppers/design1.cfg" "$work/killed-copy" 1 \
  --set fill.mass=0.2 --set time.end_time=0.05 > changed.log 2>&1 || { cat changed.log; exit 1; }
grep -q "written for another scene" changed.log && grep -q "starting the run again from t = 0" changed.log ||
  { echo "a checkpoint of other overrides was not refused and restarted"; cat changed.log; exit 1; }
python3 - "$work/killed-copy/run.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["status"] == "finished" and "resumed" not in j and j["simulated_time_s"] == 0.05, j
PY
rm -rf "$work"
echo "study: a killed run resumed from its checkpoint (bitwise the uninterrupted run); a foreign checkpoint restarted"
