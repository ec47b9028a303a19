#!/usr/bin/env bash
# Every command's output folder says where its results came from:
# provenance.toml (version, commit, the command line, the plugin files with
# their versions) and the resolved scenario(s).
set -euo pipefail
recoil=$1 source=$2 with_torch=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
hover=$source/scenarios/hover_one_shot.toml
expect_provenance() {  # folder, a piece of the command line, plugin names...
  local dir=$1 command=$2; shift 2
  local p=$dir/provenance.toml
  test -s "$p"
  grep -q "^version = '$("$recoil" --version | cut -d' ' -f2)'" "$p"
  grep -Eq "^commit = '([0-9a-f]{12}( \+ local changes)?|unknown)'" "$p"
  grep -Fq -- "$command" "$p"
  for name in "$@"; do grep -q "^name = '$name'" "$p" || { echo "$p lacks plugin $name"; exit 1; }; done
  # every plugin file named exists
  grep "^file = " "$p" | cut -d"'" -f2 | while read -r f; do test -f "$f" || { echo "no file $f"; exit 1; }; done
}
"$recoil" rollout "$hover" --out "$out/roll" --set scenario.envs=2 >/dev/null 2>&1
expect_provenance "$out/roll" "rollout $hover --out $out/roll --set scenario.envs=2" recoil_impulse pulse rate_pid position_hold
test -s "$out/roll/scenario.toml"

"$recoil" eval "$hover" --policy "soft one=plugin:position_hold,position_gain_per_s2=0.8" --policy stiff=plugin:position_hold \
  --episodes 1 --out "$out/eval" --no-plots >/dev/null 2>&1
expect_provenance "$out/eval" "--policy 'soft one=plugin:position_hold,position_gain_per_s2=0.8'" position_hold
grep -q "^for = 'soft one'" "$out/eval/provenance.toml"
# One resolved scenario per policy, with that policy's settings.
grep -q "position_gain_per_s2 = 0.8" "$out/eval/scenario.soft_one.toml"
test -s "$out/eval/scenario.stiff.toml"
if grep -q "position_gain_per_s2 = 0.8" "$out/eval/scenario.stiff.toml"; then echo "stiff got soft's gain"; exit 1; fi

# recoil tune: beside its log, with the plugin files of the candidates.
mkdir "$out/tune"
"$recoil" tune "$hover" --plugin position_hold --param position_gain_per_s2=2,0.5,1,3 --episodes 1 --evaluations 2 \
  --set scenario.envs=1 --set timing.episode_steps=100 --log "$out/tune/log.csv" >/dev/null 2>&1
test -s "$out/tune/log.csv"
expect_provenance "$out/tune" "tune $hover --plugin position_hold" position_hold rate_pid

if [ "$with_torch" = 1 ]; then
  "$recoil" train "$source/scenarios/train_it_policy.toml" --out "$out/train" --set scenario.envs=16 \
    --set train.epochs=1 --set train.minibatch_size=512 --set scenario.threads=1 >/dev/null 2>&1
  expect_provenance "$out/train" "train $source/scenarios/train_it_policy.toml" recoil_impulse pulse rate_pid
  test -s "$out/train/scenario.toml"
fi
echo ok
