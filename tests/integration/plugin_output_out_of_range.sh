#!/usr/bin/env bash
# A controller that commands rotor speeds outside [0, max_rotor_speed] and a
# policy whose action leaves [-1, 1] (plugin_abi.h) are refused like a NaN:
# `rollout` and `eval` exit 1 with one line naming the plugin, the environment,
# the time and the value, and leave no results; on the quadrotor and the
# hexarotor of the shipped scenarios.
set -euo pipefail
recoil=$1 source_dir=$2 fixtures=$3
export RECOIL_PLUGIN_PATH=$fixtures
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
short=(--set scenario.envs=2 --set timing.episode_steps=100)

expect_refused() {  # command pattern out_dir, then the command line: exit 1, the one error line, no results
  local status=0
  "$recoil" "${@:4}" > /dev/null 2> "$dir/err.txt" || status=$?
  test "$status" -eq 1 || fail "$1: exit $status, expected 1: $(cat "$dir/err.txt")"
  grep -qE "^recoil $1: error: $2" "$dir/err.txt" || fail "$1: $(cat "$dir/err.txt")"
  test ! -e "$3/timeseries.csv" && test ! -e "$3/metrics.csv" || fail "$1 left results in $3"
  ! ls "$3" 2>/dev/null | grep -q partial || fail "$1 left a partial file in $3"
}

for scenario in hover_one_shot hex_x_one_shot; do
  for value in 1e9 -600; do
    shown=$([ "$value" = 1e9 ] && echo '1e\+09' || echo "$value")
    out=$dir/$scenario$value
    expect_refused rollout "controller plugin 'fixed_speed': returned the out-of-range rotor speed for env 1 at t = 0\.5 s: rotor 3 = $shown rad/s \(rotor speeds must be finite and in \[0, 800\] rad/s, airframe\.max_rotor_speed_rad_s\)$" \
      "$out" rollout "$source_dir/scenarios/$scenario.toml" --out "$out" "${short[@]}" \
      --set 'controller.plugin="fixed_speed"' --set "controller.config.value=\"$value\"" \
      --set controller.config.after_s=0.5 --set controller.config.rotor=3 --set controller.config.env=1
  done
  echo "$scenario: rotor speeds 1e9 and -600 refused"
done

# A policy's action of 1e30: rollout and eval.
out=$dir/policy_rollout
expect_refused rollout "policy plugin 'nan': returned the out-of-range action for env 1 at t = 0\.2 s: action\[0\] = 1e\+30 \(actions must be finite and in \[-1, 1\]\)$" \
  "$out" rollout "$source_dir/scenarios/hover_one_shot.toml" --out "$out" "${short[@]}" --set 'policy.plugin="nan"' \
  --set 'policy.config.value="1e30"' --set policy.config.component=0 --set policy.config.nan_at_s=0.2 --set policy.config.env=1
out=$dir/policy_eval
expect_refused eval ".*policy plugin 'nan': returned the out-of-range action for env 0 at t = 0\.2 s: action\[0\] = 1e\+30" \
  "$out" eval "$source_dir/scenarios/hover_one_shot.toml" --out "$out" --episodes 1 --no-plots \
  --policy bad=plugin:nan --policy-set 'bad:policy.config.value="1e30"' --policy-set bad:policy.config.component=0 \
  --policy-set bad:policy.config.nan_at_s=0.2 --policy-set bad:policy.config.env=0
echo "policy action 1e30 refused by rollout and eval"
echo "plugin outputs out of range: ok"
