#!/usr/bin/env bash
# One run of the study (the Snakefile's rule run): polydem-solve SCENE --out DIR, or, when an earlier
# attempt that was killed or interrupted left DIR/checkpoint.bin, polydem-solve --resume DIR with the same
# scene and overrides, so a killed polyhedron run continues from its last checkpoint instead of t = 0.
# The resumed run ends bitwise as an uninterrupted one would (solver/DESIGN.md, "Run lifecycle").
# A checkpoint the solver refuses (exit 2: another binary, another scene or overrides, a damaged file,
# a finished run) is reported and the run starts again from t = 0; any other failure of the resumed run
# (unstable, disk full, a signal) is the job's result, as it would be for a fresh run.
#
# usage: study/solve_run.sh SOLVER SCENE DIR THREADS [polydem-solve options: --set KEY=VALUE ...]
set -uo pipefail
[ $# -ge 4 ] || { echo "usage: study/solve_run.sh SOLVER SCENE DIR THREADS [OPTIONS...]" >&2; exit 2; }
solver=$1 scene=$2 dir=$3 threads=$4
shift 4
# An archived run (polydem-post archive: archive.json, run.json and hopper_mass.csv, no frames or
# mass.csv) is kept, never run again. The Snakefile refuses an archive tree before it schedules a job
# (it would delete the archive's run.json first); this guards the script used by hand.
if [ -f "$dir/archive.json" ]; then
  echo "study: $dir is an archived run ($dir/archive.json): archives are kept, not run again; give" \
       "Snakemake a results tree of its own (--config results=DIR) and the archive as --config archive=DIR" >&2
  exit 2
fi
# The Snakefile's mark of a run directory it found unfinished without a record of it (rule run's inputs).
rm -f "$dir/unfinished.flag"
if [ -f "$dir/checkpoint.bin" ]; then
  echo "study: $dir holds a checkpoint: resuming it" >&2
  "$solver" --resume "$dir" "$scene" --threads "$threads" "$@"
  rc=$?
  [ $rc -eq 2 ] || exit $rc
  echo "study: the checkpoint in $dir cannot be resumed (see above): starting the run again from t = 0" >&2
fi
exec "$solver" "$scene" --out "$dir" --overwrite --threads "$threads" "$@"
