#!/usr/bin/env bash
# train.population_selection_episodes: once the members are done, each
# member's policy.pt flies again on other episodes, and the members rank on
# those flights. Two members of the field recipe: member 1 a two-epoch
# training whose best check is recorded as flawless, member 2 the shipped
# field policy whose best check is recorded as losing airframes. On their
# records member 1 ranks first; flown again, the two-epoch policy loses
# airframes and field.pt does not, so member 2 is chosen. The flights'
# numbers are those `recoil eval` gives for the same policy and episodes.
set -euo pipefail
recoil=$1 scenario=$2 field=$3 protocol=$4
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
tiny=(--seed 5 --set scenario.envs=16 --set 'train.hidden_sizes=[16, 16]' --set train.horizon_steps=64
      --set train.minibatch_size=512 --set train.epochs=2 --set train.quality_every=1 --set train.quality_episodes=2
      --set train.curriculum.0.from_epoch=1 --set train.population=2 --set train.population_selection_episodes=0)
"$recoil" train "$scenario" --out "$out/pop" "${tiny[@]}" > /dev/null 2> "$out/first.err" ||
  { tail -20 "$out/first.err"; exit 1; }
# The records: member 1 flawless, member 2 losing five of its check's episodes.
record() {  # record FILE LOST P_X
  sed -i -e "s/^quality_lost = .*/quality_lost = $2/" -e "s/^quality_p_x_m = .*/quality_p_x_m = $3/" -e "s/^quality_target_ratio = .*/quality_target_ratio = 0.5/" "$1"
}
record "$out/pop/member_1/policy_quality_best.toml" 0 0.01
record "$out/pop/member_2/policy_quality_best.toml" 5 0.05
cp "$field" "$out/pop/member_2/policy.pt"

# Ranked on the records (no flights, as the recipe's 128 episodes are turned off above): member 1.
"$recoil" train "$scenario" --out "$out/pop" "${tiny[@]}" --resume > "$out/records.txt" 2> "$out/records.err" ||
  { cat "$out/records.err"; exit 1; }
grep -q "policy.pt is member 1's" "$out/records.txt" || { cat "$out/records.txt"; exit 1; }
cmp "$out/pop/policy.pt" "$out/pop/member_1/policy.pt"
if grep -q "flown again" "$out/records.err"; then echo "flew the members without train.population_selection_episodes"; exit 1; fi

# Flown again on 8 episodes of seed 99: member 2.
again=(--set train.population_selection_episodes=8 --set train.population_selection_seed=99)
"$recoil" train "$scenario" --out "$out/pop" "${tiny[@]}" "${again[@]}" --resume > "$out/again.txt" 2> "$out/again.err" ||
  { cat "$out/again.err"; exit 1; }
cat "$out/again.txt"
grep -q "flying each member's best check again on 8 episodes of seed 99" "$out/again.err"
grep -q "policy.pt is member 2's" "$out/again.txt" || { cat "$out/again.txt"; exit 1; }
cmp "$out/pop/policy.pt" "$field"
csv="$out/pop/population.csv"
col() { head -1 "$csv" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
value() { awk -F, -v k="$1" -v c="$(col "$2")" 'NR > 1 && $1 == k { print $c }' "$csv"; }
test "$(value 1 lost)" = 0 && test "$(value 2 lost)" = 5
test "$(value 1 again_lost)" -gt 0 || { echo "the two-epoch member lost nothing flown again"; cat "$csv"; exit 1; }
test "$(value 2 again_lost)" = 0 || { echo "field.pt lost airframes flown again"; cat "$csv"; exit 1; }
test "$(value 2 chosen)" = 1 && test "$(value 1 chosen)" = 0

# field.pt's flights are `recoil eval`'s on the quality protocol with that seed
# and episode count: the protocol's p_x and each condition's lost episodes.
"$recoil" eval "$protocol" --set scenario.seed=99 --episodes 8 --policy field="$field" --out "$out/eval" > /dev/null
p_x=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i } NR > 1 && $c["policy"] == "field" { print $c["p_x"] }' \
  "$out/eval/metrics.csv")
awk -v a="$p_x" -v b="$(value 2 again_p_x_m)" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-8 * a) }' ||
  { echo "flown again p_x $(value 2 again_p_x_m), recoil eval $p_x"; exit 1; }
echo ok
