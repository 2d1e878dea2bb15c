#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build the two programs, run the
# default scene (design 1 with spheres: fill, settle, open the gate, discharge) and print the postproc
# result line. Extra arguments go to polydem-solve, e.g. --threads 1 or --set particles.friction=0.4.
#
# Each shape gets its own run directory, named as the study names its runs: runs/d1-<shape>, with
# -cp1 for the paper's contact-point approach #1 (runs/d1-sphere, runs/d1-cls1, runs/d1-ps3-cp1). That
# directory is replaced when the script runs again; --out DIR writes elsewhere and replaces nothing.
# A second call does no apt work (setup-debian.sh checks the packages and calls apt only for missing
# ones) and rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

shape=sphere
contact_points=2
own_out=0
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  arg=${args[i]}
  value=
  case "$arg" in
    --set | -s) value=${args[i + 1]:-} ;;
    --set=*) value=${arg#--set=} ;;
    --out | -o | --out=*) own_out=1 ;;
  esac
  value=${value// /}
  case "$value" in
    particles.shape=*) shape=${value#particles.shape=} ;;
    polyhedra.contact_points=*) contact_points=${value#polyhedra.contact_points=} ;;
  esac
done

bash scripts/setup-debian.sh
if [ ! -f build/CMakeCache.txt ]; then
  # Configured as scripts/build.sh does (Ninja and ccache when present), but only the two programs are
  # built here: the test suites and benchmarks are not needed to run a scene.
  command -v ninja >/dev/null 2>&1 && export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
  command -v ccache >/dev/null 2>&1 && export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "$(nproc)" --target polydem-solve polydem-post

solve=(./build/solver/polydem-solve hoppers/design1.cfg)
if [ $own_out -eq 1 ]; then
  # polydem-solve refuses an --out that holds an earlier run unless the caller passes --overwrite.
  "${solve[@]}" "$@"
  out=
  for ((i = 0; i < ${#args[@]}; ++i)); do
    case "${args[i]}" in
      --out | -o) out=${args[i + 1]:-} ;;
      --out=*) out=${args[i]#--out=} ;;
    esac
  done
else
  out=runs/d1-$shape
  case "$shape" in
    ps1 | ps2 | ps3 | polyhedron) [ "$contact_points" = 1 ] && out=$out-cp1 ;;
  esac
  "${solve[@]}" --out "$out" --overwrite "$@"
fi
./build/postproc/polydem-post discharge "$out"
