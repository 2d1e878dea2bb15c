#!/usr/bin/env bash
# The study of Hoehner, Wirtz & Scherer (2012) from one command on a fresh Debian 12 machine: install
# what is missing, build, then run the Snakemake workflow (study/Snakefile) over the 45-run matrix and
# write the tables and plots into the results tree (study/runs/full, or study/runs/quick).
#
# usage: scripts/run-study.sh [--quick] [SNAKEMAKE ARGUMENTS...]
#   --quick            the quick matrix (study/quick.yaml: 0.2 kg, 1.2 s; a smoke check, not the study)
#   anything else      goes to snakemake, e.g. --dry-run, --cores 1, --profile study/profiles/slurm,
#                      --config only=[d1-sphere,d1-ps3], or a target such as zones_runs
# Without --profile, the local profile (study/profiles/local: 2 cores, rerun incomplete runs) is used.
# Finished runs are skipped; run it again after an interruption to finish the rest. See study/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=()
args=()
profile=(--profile study/profiles/local)
for arg in "$@"; do
  case "$arg" in
    --quick) quick=(--configfile study/quick.yaml) ;;
    --profile | --profile=*) profile=() args+=("$arg") ;;
    *) args+=("$arg") ;;
  esac
done
bash scripts/setup-debian.sh
bash scripts/build.sh
# Targets and snakemake's own options first: --configfile takes every word after it as a file.
exec snakemake "${args[@]}" -s study/Snakefile "${profile[@]}" "${quick[@]}"
