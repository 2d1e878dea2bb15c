#!/usr/bin/env bash
# Installs the Debian packages polydem builds and runs with. Idempotent: packages already present are
# not touched, and apt is not called at all when nothing is missing.
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libtbb-dev libboost-program-options-dev libgtest-dev
          paraview-dev python3-paraview xvfb xauth liblz4-dev libdouble-conversion-dev libutfcpp-dev
          nlohmann-json3-dev snakemake clang-14 libclang-rt-14-dev strace)  # strace: the SIGKILL-at-rename test
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=900 update -q
"${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=900 install -y -q "${missing[@]}"
