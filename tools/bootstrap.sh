#!/usr/bin/env bash
# Installs what is missing (Debian packages only), then configures and builds
# recoil into build/ (the binary is build/bin/recoil). Safe to run again.
#   tools/bootstrap.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make pkg-config
  libbullet-dev libeigen3-dev libboost-dev libboost-filesystem-dev
  libtomlplusplus-dev libcli11-dev libgtest-dev
  libtorch-dev libopenblas0-openmp
  gnuplot-nox
  clang libclang-rt-14-dev        # the fuzz tests (tests/fuzz)
  slurm-wlm munge                 # the Slurm test (tools/slurm-test.sh)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# -j2: a libtorch translation unit takes ~1.3 GB and 30 s to compile.
cmake --build build -j2
echo "bootstrap: built build/bin/recoil"
