#!/usr/bin/env bash
# A plugin that crashes (a real SIGSEGV in a trigger's or a policy's step())
# is named: one line on stderr with the signal, the plugin's slot, name and
# file and the call that was running; the process still ends by the signal
# (exit status 128 + 11), and `rollout` and `eval` leave no temporary file.
# A sanitizer build (third argument 1) reports the fault after our line and
# exits through its own handler instead.
set -euo pipefail
recoil=$1 source_dir=$2 fixtures=$3 sanitized=${4:-0}
export RECOIL_PLUGIN_PATH=$fixtures
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

expect_crash_named() {  # out_dir kind file, then the command
  local out=$1 kind=$2 file=$3 status=0
  "$recoil" "${@:4}" > /dev/null 2> "$dir/err.txt" || status=$?
  if [ "$sanitized" = 1 ]; then
    test "$status" -ne 0 || fail "exit 0 after a crash"
  else
    test "$status" -eq 139 || fail "exit $status, expected death by SIGSEGV (139): $(cat "$dir/err.txt")"
  fi
  grep -qxF "recoil: SIGSEGV in the $kind plugin 'segfault' ($fixtures/$file), in its step()" "$dir/err.txt" ||
    fail "no line naming the plugin: $(cat "$dir/err.txt")"
  test "$(grep -c '^recoil: SIG' "$dir/err.txt")" -eq 1 || fail "more than one line: $(cat "$dir/err.txt")"
  if ls "$out" 2>/dev/null | grep -q partial; then ls -la "$out"; fail "temporary files left in $out"; fi
}

small=(--set scenario.envs=4 --set scenario.threads=2 --set timing.episode_steps=200)
expect_crash_named "$dir/trigger" trigger trigger_segfault.so rollout "$source_dir/scenarios/hover_one_shot.toml" \
  --out "$dir/trigger" "${small[@]}" --set 'trigger.plugin="segfault"' --set trigger.config.at_s=1.0
echo "rollout: the trigger's crash named, no partial file"
expect_crash_named "$dir/policy" policy policy_segfault.so eval "$source_dir/scenarios/hover_one_shot.toml" \
  --out "$dir/policy" --episodes 2 --no-plots --policy crash=plugin:segfault --set timing.episode_steps=200
echo "eval: the policy's crash named, no partial file"
echo "plugin crash named: ok"
