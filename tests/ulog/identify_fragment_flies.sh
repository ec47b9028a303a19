#!/usr/bin/env bash
# The scenario fragment `recoil identify --out` writes validates and flies:
# from a log of a rollout with 3 steps of action latency and gyro noise, and
# from a real PX4 log, the fragment appended to tests/ulog/identify_base.toml
# passes `recoil validate` and `recoil rollout`; the thrust coefficient it
# gives for the recoil log is the scenario's (2.5e-5) within 0.1 %.
#   identify_fragment_flies.sh RECOIL SOURCE_DIR WORK_DIR
set -euo pipefail
recoil=$1 src=$2 work=$3/identify_fragment
rm -rf "$work" && mkdir -p "$work"
"$recoil" rollout "$src/scenarios/hover_one_shot.toml" --out "$work/run" --ulog --set scenario.envs=1 \
  --set action.latency_steps=[3,3] --set observation.body_rate_noise_rad_s=0.02 >/dev/null
for log in "$work"/run/ulog/*.ulg "$src/tests/fixtures/px4_logs/sample_log_small.ulg"; do
  name=$(basename "$log" .ulg)
  "$recoil" identify "$log" --mass 3.1 --out "$work/$name.toml" >/dev/null
  grep -q "^\[airframe\]" "$work/$name.toml" || { echo "FAIL: $name: no [airframe] in the fragment"; cat "$work/$name.toml"; exit 1; }
  cat "$src/tests/ulog/identify_base.toml" "$work/$name.toml" >"$work/$name.scenario.toml"
  "$recoil" validate "$work/$name.scenario.toml"
  "$recoil" rollout "$work/$name.scenario.toml" --out "$work/$name.flown" >/dev/null
  [ -s "$work/$name.flown/timeseries.csv" ] || { echo "FAIL: $name: no timeseries"; exit 1; }
  echo "--- $name:"; cat "$work/$name.toml"
done
c=$(awk '$1 == "thrust_coefficient" {print $3}' "$work/position_hold_env0_episode0.toml")
awk -v c="$c" 'BEGIN {e = (c - 2.5e-5) / 2.5e-5; if (e < 0) e = -e; if (e > 1e-3) {print "FAIL: thrust_coefficient " c; exit 1}}'
grep -q "^body_rate_noise_rad_s = 0.0" "$work/position_hold_env0_episode0.toml" || { echo "FAIL: no gyro noise"; exit 1; }
