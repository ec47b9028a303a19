#!/usr/bin/env bash
# A training whose simulation diverges (a second disturbance of 1e300 N: every
# episode runs away in its first step) fails as rollout and eval do on the same
# scenario: exit 3, one line saying how many episodes diverged and where the
# first did, before that epoch updates the networks; no policy.pt (nor
# policy_unfinished.pt or checkpoint.pt) is written and nothing half-written is left.
set -euo pipefail
recoil=$1 scenario=$2 fixtures=$3
export RECOIL_PLUGIN_PATH=$fixtures
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
huge=(--set 'disturbance.1.plugin="nan_force"' --set 'disturbance.1.config.value="1e300"'
      --set disturbance.1.config.every_env=true)
small=(--set scenario.envs=16 --set scenario.threads=1 --set timing.episode_steps=100 --set 'train.hidden_sizes=[16, 16]'
       --set train.minibatch_size=256 --set train.horizon_steps=32 --set train.epochs=3 --set train.threads=1)

status=0
"$recoil" train "$scenario" --out "$dir/run" --seed 1 "${small[@]}" "${huge[@]}" > "$dir/out.txt" 2> "$dir/err.txt" || status=$?
test "$status" -eq 3 || fail "train: exit $status, expected 3 (diverged): $(cat "$dir/err.txt")"
grep -qE '^recoil train: error: the simulation diverged in [0-9]+ of the [0-9]+ episodes that ended in epoch 1 \(the first: env [0-9]+ at t = [0-9.]+ s, \|e_p\| = .*\); no policy\.pt written$' "$dir/err.txt" ||
  fail "train: $(cat "$dir/err.txt")"
for file in policy.pt policy_unfinished.pt checkpoint.pt; do test ! -e "$dir/run/$file" || fail "train wrote $file"; done
! ls "$dir/run" | grep -q partial || fail "train left $(ls "$dir/run")"
echo "train: exit 3, no policy"

# The same scenario: rollout exits 3 too.
status=0
"$recoil" rollout "$scenario" --out "$dir/rollout" --set scenario.envs=2 --set timing.episode_steps=5 "${huge[@]}" \
  > /dev/null 2> "$dir/err.txt" || status=$?
test "$status" -eq 3 || fail "rollout: exit $status, expected 3: $(cat "$dir/err.txt")"
echo "train diverged: ok"
