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
  zlib1g-dev                      # the policy and checkpoint readers' archive check
  gnuplot-nox
  gcc-arm-none-eabi libnewlib-arm-none-eabi  # recoil export: the C built for a Cortex-M7 (tests/deploy)
  clang libclang-rt-14-dev        # the fuzz tests (tests/fuzz)
  slurm-wlm munge                 # the Slurm test (tools/slurm-test.sh)
)
command -v npm >/dev/null || packages+=(nodejs npm)  # recoil export: policy.onnx run by onnxruntime-web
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

# The replay page (tools/web): Node.js packages pinned in package-lock.json,
# installed by `npm ci` (again only when the lock file changed), and Debian's
# chromium, which its browser tests drive.
web=()
command -v npm >/dev/null || web+=(nodejs npm)
dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q "install ok installed" || web+=(chromium)
if ((${#web[@]})); then
  echo "bootstrap: installing ${web[*]}"
  [ "$(id -u)" -eq 0 ] && as_root="" || as_root="sudo"
  $as_root apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -qq --no-install-recommends "${web[@]}" >/dev/null
fi
if ! cmp -s tools/web/package-lock.json tools/web/node_modules/.recoil-installed-lock; then
  echo "bootstrap: npm ci in tools/web"
  (cd tools/web && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp tools/web/package-lock.json tools/web/node_modules/.recoil-installed-lock
fi
# The pinned npm packages of the deploy tests (tools/deploy/package-lock.json), again only when the lock changed.
if ! cmp -s tools/deploy/package-lock.json tools/deploy/node_modules/.recoil-installed-lock 2>/dev/null; then
  echo "bootstrap: npm ci in tools/deploy"
  npm ci --prefix tools/deploy --no-audit --no-fund --loglevel=error >/dev/null
  cp tools/deploy/package-lock.json tools/deploy/node_modules/.recoil-installed-lock
fi
# The pinned npm packages of the PX4 checks (tools/px4: node-mavlink), again only when the lock changed.
if ! cmp -s tools/px4/package-lock.json tools/px4/node_modules/.recoil-installed-lock 2>/dev/null; then
  echo "bootstrap: npm ci in tools/px4"
  npm ci --prefix tools/px4 --no-audit --no-fund --loglevel=error >/dev/null
  cp tools/px4/package-lock.json tools/px4/node_modules/.recoil-installed-lock
fi

# The pinned ULog reader of the flight-log tests (tools/ulog/package-lock.json: @foxglove/ulog), again only when the lock changed.
if ! cmp -s tools/ulog/package-lock.json tools/ulog/node_modules/.recoil-installed-lock 2>/dev/null; then
  echo "bootstrap: npm ci in tools/ulog"
  npm ci --prefix tools/ulog --no-audit --no-fund --loglevel=error >/dev/null
  cp tools/ulog/package-lock.json tools/ulog/node_modules/.recoil-installed-lock
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# -j2: a libtorch translation unit takes ~1.3 GB and 30 s to compile.
cmake --build build -j2
echo "bootstrap: built build/bin/recoil"
