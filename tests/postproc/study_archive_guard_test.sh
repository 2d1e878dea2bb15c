#!/usr/bin/env bash
# study/solve_run.sh refuses a run directory that holds an archived run (archive.json), exit 2, and
# leaves its files as they were; the solver is never called (a stand-in records any call). And, where
# snakemake is installed, the Snakefile refuses a results tree holding one.
# usage: study_archive_guard_test.sh SOURCE_DIR WORK_DIR
set -uo pipefail
source_dir=$1 work=$2
rm -rf "$work" && mkdir -p "$work/d1-sphere"
cd "$work"
printf '{"archive_version": 1}\n' > d1-sphere/archive.json
printf '{"status": "finished"}\n' > d1-sphere/run.json
printf 'time_s,hopper_mass_kg\n0,15\n' > d1-sphere/hopper_mass.csv
before=$(cat d1-sphere/* | md5sum)
printf '#!/usr/bin/env bash\necho called >> %s/solver_called\n' "$work" > stand_in_solver && chmod +x stand_in_solver
bash "$source_dir/study/solve_run.sh" ./stand_in_solver scene.cfg d1-sphere 1 --set fill.mass=1 2> guard.err
rc=$?
fail=0
[ $rc -eq 2 ] || { echo "exit code $rc, expected 2"; fail=1; }
grep -q "d1-sphere is an archived run" guard.err || { echo "message does not name the archive:"; cat guard.err; fail=1; }
[ ! -e solver_called ] || { echo "the solver was called on an archived run"; fail=1; }
[ "$(cat d1-sphere/* | md5sum)" = "$before" ] || { echo "the archived run's files changed"; fail=1; }
[ "$(ls d1-sphere | wc -l)" -eq 3 ] || { echo "files added to the archived run: $(ls d1-sphere)"; fail=1; }
# A directory without archive.json still reaches the solver (the guard is not a blanket refusal).
mkdir -p d2-sphere
bash "$source_dir/study/solve_run.sh" ./stand_in_solver scene.cfg d2-sphere 1 2>/dev/null
[ -e solver_called ] || { echo "the solver was not called for a plain run directory"; fail=1; }
# Snakemake itself refuses a results tree holding archives before it schedules anything: it would
# delete the archive's run.json (an old output) before the job, so solve_run.sh's guard comes too late.
if command -v snakemake > /dev/null; then
  rm -f solver_called
  snakemake -s "$source_dir/study/Snakefile" --cores 1 --config "results=$work" "only=[d1-sphere]" \
    -- d1-sphere/run.json d1-sphere/mass.csv > snakemake.out 2>&1
  rc=$?
  [ $rc -ne 0 ] || { echo "snakemake accepted a results tree holding an archived run"; fail=1; }
  grep -q "holds archived runs (d1-sphere" snakemake.out ||
    { echo "snakemake's message does not name the archived run:"; cat snakemake.out; fail=1; }
  [ "$(cat d1-sphere/* | md5sum)" = "$before" ] && [ "$(ls d1-sphere | wc -l)" -eq 3 ] ||
    { echo "snakemake changed the archived run: $(ls d1-sphere)"; fail=1; }
  [ ! -e solver_called ] || { echo "snakemake called the solver"; fail=1; }
fi
[ $fail -eq 0 ] && echo "study: an archived run is refused and left as it was"
exit $fail
