#!/usr/bin/env bash
# recoil's ULog reader and @foxglove/ulog list the same subscriptions (msg_id,
# name, multi_id) with the same message counts, and the same count of logged
# lines, on both real PX4 logs and on a log `recoil rollout --ulog` wrote.
#   reader_matches_foxglove.sh RECOIL SOURCE_DIR WORK_DIR
set -euo pipefail
recoil=$1 src=$2 work=$3/ulog_reader_matches
rm -rf "$work" && mkdir -p "$work"
"$recoil" rollout "$src/scenarios/hover_one_shot.toml" --out "$work/run" --ulog --set scenario.envs=1 >/dev/null
for log in "$src"/tests/fixtures/px4_logs/sample.ulg "$src"/tests/fixtures/px4_logs/sample_log_small.ulg "$work"/run/ulog/*.ulg; do
  "$recoil" identify --topics "$log" >"$work/recoil.txt"
  node "$src/tests/ulog/foxglove_topics.mjs" "$log" >"$work/foxglove.txt"
  if ! diff "$work/recoil.txt" "$work/foxglove.txt" >"$work/diff.txt"; then
    echo "FAIL: $log: recoil's reader and @foxglove/ulog differ (< recoil, > foxglove):"; head -20 "$work/diff.txt"; exit 1
  fi
  echo "$(basename "$log"): $(($(wc -l <"$work/recoil.txt") - 1)) subscriptions, $(awk '$1 != "logs" {n += $4} END {print n}' "$work/recoil.txt") data messages, the same in both"
done
