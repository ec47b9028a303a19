#!/usr/bin/env bash
# Policies trained with different settings share one evaluation: each carries
# its own overrides (history, trigger) on the same episodes; a policy flown
# under another trigger than it was trained with is warned about, in the
# report too; an override that would change the episodes is refused.
source "$(dirname "$0")/scratch_folder.sh"
recoil=$1 source=$2
train=$source/scenarios/train_it_policy.toml
paper=$source/scenarios/paper.toml
# A tiny H = 2 policy trained with the pulse trigger (it need not fly well).
"$recoil" train "$train" --out "$out/h2" --seed 3 --set scenario.threads=1 --set scenario.envs=16 \
  --set train.epochs=1 --set train.minibatch_size=512 --set observation.history_steps=2 >/dev/null 2>&1

# The H = 2 policy flies the H = 0 scenario with its own history, from its file,
# and shares one table with the H = 0 IT-Policy; a --policy-set of the same says no more.
"$recoil" eval "$paper" --policy H2="$out/h2/policy.pt" --episodes 2 --out "$out/own_history" --no-plots \
  >/dev/null 2>"$out/own_history.err" || { cat "$out/own_history.err"; exit 1; }
grep -q '^history_steps = 2$' <(sed -n '/^\[observation\]/,/^\[/p' "$out/own_history/scenario.H2.toml")
"$recoil" eval "$paper" --policy IT="$source/scenarios/policies/it_policy.pt" --policy H2="$out/h2/policy.pt" \
  --policy-set H2:observation.history_steps=2 --episodes 2 --out "$out/both" --no-plots >/dev/null 2>"$out/both.err"
test "$(wc -l < "$out/both/metrics.csv")" -eq 3
grep -q '^| H2 |' "$out/both/report.md"
grep -q -- '- H2: `observation.history_steps=2`' "$out/both/report.md"
# The same episodes: fire time and shot time per episode (an untrained policy may
# be lost before its shot lands, so the delivered impulse may differ).
cut -d, -f2,11,12 <(grep '^IT,' "$out/both/episodes.csv") > "$out/it.episodes"
cut -d, -f2,11,12 <(grep '^H2,' "$out/both/episodes.csv") > "$out/h2.episodes"
cmp "$out/it.episodes" "$out/h2.episodes"
# The training-curve figure says what each policy was trained with.
"$recoil" eval "$paper" --policy H2="$out/h2/policy.pt" --policy-set H2:observation.history_steps=2 \
  --policy Nominal="$source/scenarios/policies/nominal.pt" --train-log H2="$out/h2/train_log.csv" \
  --train-log Nominal="$source/scenarios/policies/nominal_train_log.csv" --episodes 1 --out "$out/curves" >/dev/null 2>&1
grep -q "title 'H2 (trained with recoil_impulse, warned by pulse)' noenhanced" "$out/curves/plot_data/plots.gp"
grep -q "title 'Nominal (trained without a disturbance, no warning)' noenhanced" "$out/curves/plot_data/plots.gp"
test -s "$out/curves/training_curves.png"
# Both fly in the world they were trained in (the paper's drone and cannon, pulse): no warning.
if grep -q "warning" "$out/both.err"; then echo "spurious trigger warning"; cat "$out/both.err"; exit 1; fi

# Flown under another trigger than it was trained with: a warning, in the report too.
"$recoil" eval "$paper" --policy H2="$out/h2/policy.pt" --policy-set H2:observation.history_steps=2 \
  --policy-set H2:trigger.plugin=countdown --episodes 1 --out "$out/other" --no-plots >/dev/null 2>"$out/other.err"
grep -q "warning: H2: flown in another world than it was trained in: trained with trigger 'pulse', flies under 'countdown'" "$out/other.err"
grep -q "\*\*Warning:\*\* H2: flown in another world than it was trained in: trained with trigger 'pulse', flies under 'countdown'" "$out/other/report.md"
# Same plugin, another configuration: also a warning.
"$recoil" eval "$paper" --policy H2="$out/h2/policy.pt" --policy-set H2:observation.history_steps=2 \
  --policy-set H2:trigger.config.level=0.5 --episodes 1 --out "$out/level" --no-plots >/dev/null 2>"$out/level.err"
grep -q "warning: H2: flown in another world than it was trained in: trained with trigger 'pulse' configured trigger.config.level 1 → 0.5" "$out/level.err"
# Another drone: the warning names what differs.
"$recoil" eval "$paper" --set airframe.mass_kg=4.2 --policy H2="$out/h2/policy.pt" --episodes 1 --out "$out/heavy" \
  --no-plots >/dev/null 2>"$out/heavy.err"
grep -q "warning: H2: flown in another world than it was trained in: airframe.mass_kg 3.1 → 4.2" "$out/heavy.err"
grep -q -- "- H2: flown in another world than it was trained in: airframe.mass_kg 3.1 → 4.2" "$out/heavy/report.md"

# An override that decides the episodes is refused, with nothing written.
if "$recoil" eval "$paper" --policy H2="$out/h2/policy.pt" --policy-set H2:shot.lead_time_s=1.0 --episodes 1 \
    --out "$out/bad" >/dev/null 2>"$out/bad.err"; then
  echo "a per-policy shot.* override was accepted"; exit 1
fi
grep -q "shot.\* decides the shared episodes" "$out/bad.err"
test ! -e "$out/bad/metrics.csv"
# A --policy-set naming no policy, and two policies of one name: errors.
if "$recoil" eval "$paper" --policy A=plugin:position_hold --policy-set B:observation.history_steps=2 --episodes 1 \
    --out "$out/bad2" >/dev/null 2>"$out/bad2.err"; then echo "unknown --policy-set name accepted"; exit 1; fi
grep -q "NAME one of the --policy names" "$out/bad2.err"
if "$recoil" eval "$paper" --policy A=plugin:position_hold --policy A=plugin:position_hold --episodes 1 \
    --out "$out/bad3" >/dev/null 2>"$out/bad3.err"; then echo "duplicate policy names accepted"; exit 1; fi
grep -q "two policies of that name" "$out/bad3.err"

# [[eval.policy]] carries the same: `set = [...]`, checked with file:line.
cat > "$out/two.toml" <<TOML
[scenario]
seed = 5
[eval]
episodes = 1
[[eval.policy]]
name = "IT"
file = "$source/scenarios/policies/it_policy.pt"
[[eval.policy]]
name = "H2"
file = "$out/h2/policy.pt"
set = ["observation.history_steps=2"]
TOML
"$recoil" run "$out/two.toml" --out "$out/run" >/dev/null 2>"$out/run.err" || { cat "$out/run.err"; exit 1; }
test "$(wc -l < "$out/run/metrics.csv")" -eq 3
printf '[[eval.policy]]\nname = "X"\nfile = "plugin:position_hold"\nset = ["initial.position_m=[1,1,1]"]\n' > "$out/bad.toml"
if "$recoil" run "$out/bad.toml" --out "$out/run_bad" >/dev/null 2>"$out/run_bad.err"; then echo "bad set accepted"; exit 1; fi
grep -q "bad.toml:4: eval.policy\[0\].set: X: policy override 'initial.position_m=\[1,1,1\]'" "$out/run_bad.err"

# A policy trained for other body rates (the shipped it_robust: 6 rad/s) flies
# them by default; the figures show its commands in rad/s by its own scaling, as
# timeseries.csv does.
robust=$source/scenarios/policies/it_robust.pt
"$recoil" eval "$paper" --policy R="$robust" --policy IT="$source/scenarios/policies/it_policy.pt" --episodes 1 \
  --out "$out/rates" >/dev/null 2>&1
grep -q '^max_body_rate_rad_s = 6' <(sed -n '/^\[action\]/,/^\[/p' "$out/rates/scenario.R.toml")
for name in R IT; do
  plotted=$(awk '!/^#/ { v = $7 < 0 ? -$7 : $7; if (v > m) m = v } END { printf "%.6f", m }' "$out/rates/plot_data/$name.dat")
  flown=$(awk -F, -v p="$name" 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
    $1 == p && $3 == 0 { v = $c["u_wy"] < 0 ? -$c["u_wy"] : $c["u_wy"]; if (v > m) m = v } END { printf "%.6f", m }' \
    "$out/rates/timeseries.csv")
  echo "$name: max |w_ref_y| plotted $plotted rad/s, flown $flown rad/s"
  awk -v a="$plotted" -v b="$flown" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b > 0.5 && d <= 1e-4 * b) }'
done
echo ok
