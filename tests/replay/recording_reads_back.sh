#!/usr/bin/env bash
# `recoil eval --mcap` and `recoil rollout --mcap`, read back by @mcap/core (read_mcap.mjs).
#   recording_reads_back.sh RECOIL SCENARIO WEB_MODULES
set -euo pipefail
recoil=$1 scenario=$2
export RECOIL_WEB_MODULES=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$recoil" eval "$scenario" --policy stiff=plugin:position_hold --policy "soft one=plugin:position_hold,position_gain_per_s2=0.8" \
  --policy lost=plugin:position_hold,attitude_gain_per_s=0 --episodes 2 --out "$out/eval" --mcap --no-plots >/dev/null
test ! -e "$out/eval/replay.html"  # --no-plots: no figures, no page
node "$(dirname "$0")/read_mcap.mjs" "$out/eval"
# A rollout records too; `recoil replay --mcap` makes the same recording from the folder's CSV.
"$recoil" rollout "$scenario" --out "$out/rollout" --set scenario.envs=2 --mcap >/dev/null
test -s "$out/rollout/episodes.mcap"
mv "$out/eval/episodes.mcap" "$out/eval_episodes.mcap"
"$recoil" replay "$out/eval" --mcap >/dev/null
node "$(dirname "$0")/read_mcap.mjs" "$out/eval"
echo "recording: ok"
