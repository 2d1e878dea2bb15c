#!/usr/bin/env bash
# cmake --install puts the two tools and the shipped scenes and shapes under a prefix; the installed
# solver, moved to another prefix and given a scene copied out of share/polydem/hoppers, finds the
# shapes in share/polydem/meshes beside its own bin/ (run.json's provenance says which file it read).
# Arguments: BUILD_DIR SCRATCH_DIR
set -euo pipefail
build=$1
scratch=$2
rm -rf "$scratch"
mkdir -p "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
mv "$scratch/prefix" "$scratch/moved"
share=$scratch/moved/share/polydem
for f in bin/polydem-solve bin/polydem-post share/polydem/meshes/cube.obj share/polydem/meshes/cls1.clu \
         share/polydem/hoppers/design1.cfg share/polydem/hoppers/hoehner2012.cfg; do
  [ -f "$scratch/moved/$f" ] || { echo "not installed: $f"; exit 1; }
done
"$scratch/moved/bin/polydem-post" --help > /dev/null

mkdir -p "$scratch/elsewhere"
cp "$share/hoppers/design1.cfg" "$share/hoppers/hoehner2012.cfg" "$scratch/elsewhere/"
"$scratch/moved/bin/polydem-solve" "$scratch/elsewhere/design1.cfg" --set particles.shape=ps3 \
  --set fill.mass=0.1 --end-time 1e-4 --quiet --out "$scratch/run"
grep -q "\"$share/meshes/cube.obj\"" "$scratch/run/run.json" ||
  { echo "run.json does not name $share/meshes/cube.obj:"; grep -n "cube.obj" "$scratch/run/run.json"; exit 1; }

# The scenes installed with the tools run where they are (their ../meshes is share/polydem/meshes).
"$scratch/moved/bin/polydem-solve" "$share/hoppers/design3.cfg" --set particles.shape=cls1 \
  --set fill.mass=0.1 --end-time 1e-4 --quiet --out "$scratch/run3"
echo "installed, relocated and run: ok"
