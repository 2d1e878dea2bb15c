#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build, run the default scene
# (design 1 with spheres: fill, settle, open the gate, discharge) and print the postproc result line.
# Extra arguments go to polydem-solve, e.g. --threads 1 or --set particles.friction=0.4.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
bash scripts/build.sh
out=runs/design1
./build/solver/polydem-solve hoppers/design1.cfg --out "$out" --overwrite "$@"
./build/postproc/polydem-post discharge "$out"
