#!/usr/bin/env bash
# Regenerates the regression suite's golden files (tests/regression/golden/)
# from the current build, then shows what moved. Use it only for a deliberate
# change of the model, the protocol, a default or a shipped policy, and say in
# the commit message why the numbers moved.
#   tools/update-golden.sh            # after tools/bootstrap.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/bin/recoil ] || { echo "update-golden: no build/bin/recoil; run tools/bootstrap.sh first" >&2; exit 1; }
cmake --build build -j2 >/dev/null
RECOIL_UPDATE_GOLDEN=1 ctest --test-dir build -L regression -j2 --output-on-failure >/dev/null
# Written anew: a second pass must now compare clean.
ctest --test-dir build -L regression -j2 --output-on-failure
git --no-pager diff --stat -- tests/regression/golden
echo "update-golden: review 'git diff tests/regression/golden' and say in the commit why the numbers moved"
