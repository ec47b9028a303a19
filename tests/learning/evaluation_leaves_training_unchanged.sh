#!/usr/bin/env bash
# train.eval_every flies the mean action on its own fixed episodes: the
# training itself (losses, returns, the policy) is the same with and without
# it, policy_best.pt is the policy of the best evaluation and policy_best.toml
# says which; the diagnostics figure and summary.md are written.
set -euo pipefail
recoil=$1 scenario=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
common=(--seed 2 --set scenario.threads=1 --set scenario.envs=32 --set train.horizon_steps=64
        --set train.minibatch_size=1024 --set train.epochs=4)
"$recoil" train "$scenario" --out "$out/plain" "${common[@]}" >/dev/null 2>&1
"$recoil" train "$scenario" --out "$out/eval" "${common[@]}" --set train.eval_every=2 --set train.eval_episodes=4 \
  >"$out/eval.out" 2>&1
# Every column but the timings and eval_return: identical.
cut -d, -f1,2,4-11 "$out/plain/train_log.csv" > "$out/plain.cols"
cut -d, -f1,2,4-11 "$out/eval/train_log.csv" > "$out/eval.cols"
cmp "$out/plain.cols" "$out/eval.cols"
# eval_return: nan but at epochs 2 and 4 (the last).
test "$(cut -d, -f15 "$out/plain/train_log.csv" | sort -u | tail -n +2 | tr -d '\n')" = "nan"
cut -d, -f1,15 "$out/eval/train_log.csv" | tail -n +2 | awk -F, '($1 % 2 == 0) != ($2 != "nan") { bad = 1 } END { exit bad }'
test -s "$out/eval/policy_best.pt"
best_epoch=$(grep '^epoch = ' "$out/eval/policy_best.toml" | cut -d' ' -f3)
best=$(grep '^eval_return = ' "$out/eval/policy_best.toml" | cut -d' ' -f3)
# The recorded best is the largest eval_return of the log, at its epoch.
max_row=$(cut -d, -f1,15 "$out/eval/train_log.csv" | tail -n +2 | grep -v nan | sort -t, -k2 -g | tail -1)
test "${max_row%%,*}" = "$best_epoch"
awk -v a="${max_row#*,}" -v b="$best" 'BEGIN { exit !(a - b < 1e-6 && b - a < 1e-6) }'
test ! -e "$out/plain/policy_best.pt"
# The diagnostics: a figure, and a summary by the documented definitions.
test "$(stat -c %s "$out/eval/training.png")" -gt 20000
grep -q "final return (mean of the last 20 epochs' mean return)" "$out/eval/summary.md"
final=$(cut -d, -f4 "$out/eval/train_log.csv" | tail -n +2 | grep -v nan | awk '{ s += $1; n++ } END { printf "%.1f", s / n }')
grep -q "| final return (mean of the last 20 epochs' mean return) | $final |" "$out/eval/summary.md"
grep -q "best mean-action evaluation | $(printf '%.1f' "$best") at epoch $best_epoch" "$out/eval/summary.md"
grep -q "final return" "$out/eval.out"
echo ok
