#!/usr/bin/env bash
# The study workflow end to end on a subset of the quick configuration (study/quick.yaml): three small
# runs (design 1 spheres and CLS2, design 3 spheres) through polydem-solve, polydem-post tables, plot
# and the zones table, and archived (the archive target) with the same tables over the archives.
# Then: a second invocation has nothing to do (finished runs are skipped), a changed scene override
# makes the runs due again (a run from another scene is redone, not mixed in), and a run killed midway
# (snakemake and the solver at once, as a power cut would) is due again, not taken for finished, and a
# run that fails keeps its run.json (why it failed) and is due again. A run directory copied by hand
# into a tree without snakemake's records is judged by its run.json: finished is made, interrupted due.
#
# usage: study_quick_test.sh SOURCE_DIR SOLVER POST WORK_DIR
set -euo pipefail
source_dir=$1 solver=$2 post=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
cd "$work"  # snakemake's own log goes where it starts
plain=(-s "$source_dir/study/Snakefile" --configfile "$source_dir/study/quick.yaml" --cores 2)
common=("${plain[@]}" --rerun-incomplete)
config=(--config "results=$work/results" "solver=$solver" "post=$post" "only=[d1-sphere,d1-cls2,d3-sphere]")

snakemake "${common[@]}" "${config[@]}" > "$work/first.log" 2>&1 || { cat "$work/first.log"; exit 1; }
tables=$work/results/tables/tables.md
grep -q "estimated time of the 3 runs" "$work/first.log" || { echo "no estimate printed"; cat "$work/first.log"; exit 1; }
grep -q "| CLS2 |" "$tables" || { echo "no CLS2 row in $tables"; cat "$tables"; exit 1; }
grep -q "| sphere | .* kg/s (r²" "$tables" || { echo "no design-3 sphere rate in $tables"; cat "$tables"; exit 1; }
grep -q "^| sphere | " "$work/results/tables/zones.md" || { echo "no zones table"; exit 1; }
grep -q "^| 1 | cls2 | " "$work/results/tables/heap.md" || { echo "no heap table"; exit 1; }
! grep -q "| 3 | sphere" "$work/results/tables/heap.md" || { echo "a sloped design in the heap table"; exit 1; }
for png in mass_design1.png mass_design3.png; do
  [ -s "$work/results/plots/$png" ] || { echo "no $png"; exit 1; }
done
python3 - "$work/results" <<'PY'
import json, sys
for run in ("d1-sphere", "d1-cls2", "d3-sphere"):
    j = json.load(open("%s/%s/run.json" % (sys.argv[1], run)))
    assert j["status"] == "finished", (run, j["status"])
    assert j["stop"]["reason"] in ("end_time", "flow_stopped", "hopper_empty"), (run, j["stop"])
    assert j["scene"]["fill.mass"] == 0.2, (run, j["scene"]["fill.mass"])
PY

# The runs archived (the archive target): the tables, zones and heap rows made over the archives are
# those made over the runs' frames.
snakemake "${common[@]}" "${config[@]}" "archive=$work/kept" -- archive > "$work/archive.log" 2>&1 ||
  { echo "the archive target failed"; cat "$work/archive.log"; exit 1; }
[ ! -e "$work/kept/d1-sphere/mass.csv" ] && [ ! -e "$work/kept/d1-sphere/run.pvd" ] ||
  { echo "an archive holds the frames or mass.csv"; exit 1; }
quick_option() { python3 -c "import sys, yaml; print(yaml.safe_load(open(sys.argv[1]))[sys.argv[2]])" "$source_dir/study/quick.yaml" "$1"; }
read -r -a tables_options <<< "$(quick_option tables_options)"
read -r -a zones_options <<< "$(quick_option zones_options)"
"$post" tables "$work/kept" --out "$work/kept/tables" "${tables_options[@]}" > /dev/null
"$post" zones --table "$work/kept" --csv "$work/kept/tables/zones.csv" "${zones_options[@]}" > /dev/null
"$post" heap --table "$work/kept" --csv "$work/kept/tables/heap.csv" > /dev/null 2>&1
for f in table4.csv table5.csv table6.csv runs.csv zones.csv heap.csv; do
  cmp -s "$work/results/tables/$f" "$work/kept/tables/$f" ||
    { echo "$f over the archives differs from $f over the frames"; diff "$work/results/tables/$f" "$work/kept/tables/$f"; exit 1; }
done
grep -q "3 of the 3 runs are archived" "$work/kept/tables/tables.md" || { echo "tables.md does not say the runs are archived"; exit 1; }

snakemake "${common[@]}" "${config[@]}" --dry-run > "$work/again.log" 2>&1
grep -q "Nothing to be done" "$work/again.log" || { echo "finished runs were not skipped"; cat "$work/again.log"; exit 1; }

# A run directory copied by hand into a tree where snakemake has no record of it: taken as made when its
# run.json says finished, due again when it says interrupted (a run stopped by a signal and moved).
mkdir -p "$work/moved"
cp -r "$work/results/d1-sphere" "$work/moved/"
moved=(--config "results=$work/moved" "solver=$solver" "post=$post" "only=[d1-sphere]")
snakemake "${common[@]}" "${moved[@]}" --dry-run d1-sphere/run.json d1-sphere/mass.csv > "$work/moved.log" 2>&1
grep -q "Nothing to be done" "$work/moved.log" || { echo "a finished run moved by hand was redone"; cat "$work/moved.log"; exit 1; }
python3 - "$work/moved/d1-sphere/run.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["status"] = "interrupted"
json.dump(j, open(sys.argv[1], "w"))
PY
snakemake "${common[@]}" "${moved[@]}" --dry-run d1-sphere/run.json d1-sphere/mass.csv > "$work/moved_again.log" 2>&1
grep -Eq "^run +1 " "$work/moved_again.log" ||
  { echo "an interrupted run moved by hand is not due again"; cat "$work/moved_again.log"; exit 1; }

snakemake "${common[@]}" "${config[@]}" "set=[stop.margin=0.25, stop.idle_time=0.3]" --dry-run > "$work/changed.log" 2>&1
grep -Eq "^run +3 " "$work/changed.log" || { echo "a changed scene did not make the runs due"; cat "$work/changed.log"; exit 1; }
killed=(--config "results=$work/killed" "solver=$solver" "post=$post" "only=[d1-cls3]")
setsid snakemake "${common[@]}" "${killed[@]}" > "$work/killed.log" 2>&1 &
group=$!
for _ in $(seq 600); do [ -s "$work/killed/d1-cls3/run.json" ] && break; sleep 0.05; done
kill -KILL -- "-$group"
wait "$group" 2>/dev/null || true
[ ! -e "$work/killed/tables/tables.md" ] || { echo "the killed study finished before it was killed"; exit 1; }
# Snakemake's records know the run was cut short: without --rerun-incomplete it refuses to go on ...
if snakemake "${plain[@]}" "${killed[@]}" --dry-run > "$work/killed_seen.log" 2>&1 ||
  ! grep -q "IncompleteFilesException" "$work/killed_seen.log"; then
  echo "the killed run was not seen as incomplete"; cat "$work/killed.log" "$work/killed_seen.log"; exit 1
fi
# ... and with it (the profiles set it) the run is due again.
snakemake "${common[@]}" "${killed[@]}" --dry-run > "$work/killed_again.log" 2>&1
grep -Eq "^run +1 " "$work/killed_again.log" ||
  { echo "the killed run is not due again"; cat "$work/killed.log" "$work/killed_again.log"; exit 1; }
# A run that fails (a step far too coarse) keeps its run.json with the reason under the shipped profile
# (keep-incomplete), where snakemake alone would delete it, and it is due again on the next invocation.
failing=(--config "results=$work/failing" "solver=$solver" "post=$post" "only=[d1-sphere]"
         "set=[time.dt=1e-3, time.allow_coarse_step=true]")
if snakemake -s "$source_dir/study/Snakefile" --profile "$source_dir/study/profiles/local" \
    --configfile "$source_dir/study/quick.yaml" --cores 1 d1-sphere/run.json "${failing[@]}" > "$work/failing.log" 2>&1; then
  echo "the unstable run did not fail"; cat "$work/failing.log"; exit 1
fi
python3 - "$work/failing/d1-sphere/run.json" <<'PY' || { cat "$work/failing.log"; exit 1; }
import json, sys
j = json.load(open(sys.argv[1]))
assert j["status"] == "failed" and "try time.dt" in j["error"], (j["status"], j.get("error"))
PY
snakemake -s "$source_dir/study/Snakefile" --profile "$source_dir/study/profiles/local" \
  --configfile "$source_dir/study/quick.yaml" --cores 1 d1-sphere/run.json "${failing[@]}" --dry-run > "$work/failing_again.log" 2>&1
grep -Eq "^run +1 " "$work/failing_again.log" ||
  { echo "the failed run is not due again"; cat "$work/failing_again.log"; exit 1; }
rm -rf "$work"
echo "study quick subset: 3 runs, tables and plots; finished runs skipped; moved interrupted run redone; changed scene redone; killed run redone; failed run kept and redone"
