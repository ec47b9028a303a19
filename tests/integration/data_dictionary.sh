#!/usr/bin/env bash
# Every column of every CSV file rollout, eval and train write is defined,
# with its unit, in the columns.md written beside it.
set -euo pipefail
recoil=$1 source=$2 with_torch=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
check() {  # folder, csv files...
  local dir=$1; shift
  test -s "$dir/columns.md"
  for csv in "$@"; do
    grep -q "^## $csv$" "$dir/columns.md" || { echo "$dir/columns.md has no section for $csv"; exit 1; }
    head -1 "$dir/$csv" | tr ',' '\n' | while read -r column; do
      grep -Fq "| \`$column\` |" "$dir/columns.md" || { echo "$csv: column '$column' is not in columns.md"; exit 1; }
    done
  done
}
"$recoil" rollout "$source/scenarios/hover_one_shot.toml" --out "$out/roll" --set scenario.envs=2 >/dev/null 2>&1
check "$out/roll" timeseries.csv
"$recoil" eval "$source/scenarios/hover_one_shot.toml" --policy a=plugin:position_hold --episodes 1 --out "$out/eval" \
  --no-plots >"$out/eval.out" 2>&1
check "$out/eval" metrics.csv episodes.csv timeseries.csv
# The printed table says what its columns are.
grep -q "p_x, p_y, p_z: RMSE of the position error per axis (m)" "$out/eval.out"
grep -q "sample standard deviation (n − 1)" "$out/eval.out"
if [ "$with_torch" = 1 ]; then
  "$recoil" train "$source/scenarios/train_it_policy.toml" --out "$out/train" --set scenario.envs=16 \
    --set train.epochs=1 --set train.minibatch_size=512 --set scenario.threads=1 >/dev/null 2>&1
  check "$out/train" train_log.csv
fi
echo ok
