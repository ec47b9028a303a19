#!/usr/bin/env bash
# The replay page draws the airframe's own rotors: a hex_x rollout and a
# quad_x one, opened in headless chromium by check_rotors.mjs.
#   rotors_in_browser.sh RECOIL SOURCE_DIR WEB_MODULES
set -euo pipefail
recoil=$1 source_dir=$2
export RECOIL_WEB_MODULES=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$recoil" rollout "$source_dir/scenarios/hex_x_one_shot.toml" --out "$out/hex" --set scenario.envs=2 \
  --set timing.episode_steps=300 >/dev/null
"$recoil" rollout "$source_dir/scenarios/hover_one_shot.toml" --out "$out/quad" --set scenario.envs=2 \
  --set timing.episode_steps=300 >/dev/null
node "$(dirname "$0")/check_rotors.mjs" "$out/hex" "$out/quad"
