#!/usr/bin/env bash
# [[train.curriculum]]: a stage's overrides reach the episodes built after its
# from_epoch and not before. The stage here ends every episode at its first
# step (reward.max_error_m = 1 mm, the initial states are ±0.5 m away), so
# from epoch 3 on every episode lasts 1 step and returns −c = −50
# (docs/model.md §4); epochs 1 and 2 are those of the same training without
# the stage, column for column. A resume inside the stage carries on in it.
set -euo pipefail
recoil=$1 scenario=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
common=(--seed 3 --set scenario.threads=1 --set scenario.envs=32 --set train.horizon_steps=64
        --set train.minibatch_size=1024 --set train.epochs=4 --set train.stop_at_p_x_m=0 --set train.quality_scenario=)
# --set sets one key, so the stage goes into a copy of the scenario.
staged="$out/staged.toml"
# The copy names its world by the shipped folder (world = "worlds/..." is relative to the file).
scenario_dir=$(cd "$(dirname "$scenario")" && pwd)
sed "s|^world = \"|world = \"$scenario_dir/|" "$scenario" > "$staged"
printf '\n[[train.curriculum]]\nfrom_epoch = 2\nset = ["reward.max_error_m=0.001"]\n' >> "$staged"
"$recoil" train "$scenario" --out "$out/plain" "${common[@]}" >/dev/null 2>&1
"$recoil" train "$staged" --out "$out/staged" "${common[@]}" >/dev/null 2>&1
# Epochs 1-2: every column but the timings identical.
head -3 "$out/plain/train_log.csv" | cut -d, -f1,2,4-11 > "$out/plain.cols"
head -3 "$out/staged/train_log.csv" | cut -d, -f1,2,4-11 > "$out/staged.cols"
cmp "$out/plain.cols" "$out/staged.cols"
# Epochs 3-4: one-step episodes returning -50, many of them (32 environments x 64 steps).
tail -n 2 "$out/staged/train_log.csv" | awk -F, '$4 != -50 || $5 != 1 || $6 < 2000 { bad = 1 } END { exit bad }'
tail -n 2 "$out/plain/train_log.csv" | awk -F, '$5 == 1 { bad = 1 } END { exit bad }'
# Trained to epoch 3, then resumed to 4: the same log as the straight run.
"$recoil" train "$staged" --out "$out/resumed" "${common[@]}" --set train.epochs=3 >/dev/null 2>&1
"$recoil" train "$staged" --out "$out/resumed" "${common[@]}" --resume >/dev/null 2>&1
cmp <(cut -d, -f1,2,4-11 "$out/staged/train_log.csv") <(cut -d, -f1,2,4-11 "$out/resumed/train_log.csv")
# A stage that changes what the policy commands is one line naming it, exit 1, nothing written.
set +e
msg=$("$recoil" train "$staged" --out "$out/refused" "${common[@]}" \
  --set 'train.curriculum.0.set=["action.max_body_rate_rad_s=9"]' 2>&1)
rc=$?
set -e
test "$rc" -eq 1
grep -q 'train.curriculum\[0\]: a stage may not change what the policy reads or commands (action.max_body_rate_rad_s)' <<<"$msg"
test ! -e "$out/refused/policy.pt"
echo ok
