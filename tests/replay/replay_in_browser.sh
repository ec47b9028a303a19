#!/usr/bin/env bash
# The replay pages of `recoil eval` (or `recoil run`, the paper's policies) and
# of `recoil rollout`, opened in headless chromium by check_page.mjs.
#   replay_in_browser.sh RECOIL SOURCE_DIR WEB_MODULES paper|plugins [SCREENSHOT.png]
set -euo pipefail
recoil=$1 source_dir=$2 kind=$4 screenshot=${5:-}
export RECOIL_WEB_MODULES=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
if [ "$kind" = paper ]; then
  # The main job: every shipped policy and classical reference, eight episodes.
  (cd "$source_dir" && "$recoil" run scenarios/paper.toml --out "$out/eval" >/dev/null)
  size=$(stat -c %s "$out/eval/replay.html")
  echo "the paper run's replay.html: $size bytes"
  test "$size" -le 5000000
else
  # Without libtorch: three position-hold policies, one of which (no attitude loop) is lost early.
  "$recoil" eval "$source_dir/scenarios/hover_one_shot.toml" --policy stiff=plugin:position_hold \
    --policy soft=plugin:position_hold,position_gain_per_s2=0.8 \
    --policy lost=plugin:position_hold,attitude_gain_per_s=0 --episodes 3 --out "$out/eval" >/dev/null
fi
"$recoil" rollout "$source_dir/scenarios/hover_one_shot.toml" --out "$out/rollout" --set scenario.envs=4 >/dev/null
node "$(dirname "$0")/check_page.mjs" "$out/eval" "$out/rollout" ${screenshot:+--screenshot "$screenshot"}
