#!/usr/bin/env bash
# @foxglove/ulog reads every .ulg that `recoil rollout --ulog` and `recoil
# eval --ulog` write, and its values equal timeseries.csv (ulog_values.mjs).
#   values_equal_timeseries.sh RECOIL SOURCE_DIR WORK_DIR
set -euo pipefail
recoil=$1 src=$2 work=$3/ulog_values
rm -rf "$work" && mkdir -p "$work"
"$recoil" rollout "$src/scenarios/hover_one_shot.toml" --out "$work/rollout" --ulog --set scenario.envs=2 \
  --set scenario.episodes=2 --set timing.episode_steps=600 >/dev/null
[ "$(ls "$work/rollout/ulog" | wc -l)" = 4 ] || { echo "FAIL: rollout wrote $(ls "$work/rollout/ulog")"; exit 1; }
node "$src/tests/ulog/ulog_values.mjs" "$work/rollout"
"$recoil" eval "$src/scenarios/hover_one_shot.toml" --policy hold=plugin:position_hold \
  --policy anticipating=plugin:anticipating_hold --episodes 2 --out "$work/eval" --ulog --no-plots >/dev/null
[ "$(ls "$work/eval/ulog" | wc -l)" = 4 ] || { echo "FAIL: eval wrote $(ls "$work/eval/ulog")"; exit 1; }
node "$src/tests/ulog/ulog_values.mjs" "$work/eval"
