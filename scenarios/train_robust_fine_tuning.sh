#!/usr/bin/env bash
# it_robust.pt and i_robust.pt: one fine-tuning stage of 300 epochs each,
# from policies/it_robust_from_scratch.pt and policies/i_robust_from_scratch.pt
# (scenarios/train_it_robust.toml and train_i_robust.toml trained from random
# weights, seed 1). Why each setting: docs/results/robustness.md, the
# seventh round.
#   scenarios/train_robust_fine_tuning.sh [OUT]     (from the repository root;
#   OUT defaults to runs/robust_fine_tuning; OUT/it_robust/policy.pt is
#   it_robust.pt, OUT/i_robust/policy.pt is i_robust.pt)
# One thread, ~100 s per policy on the 2-core build machine; the same
# command reproduces both files byte for byte there.
set -euo pipefail
out=$(realpath -m "${1:-runs/robust_fine_tuning}")
recoil=${RECOIL:-build/bin/recoil}
common=(--seed 1 --set scenario.threads=1 --set train.threads=1
        # Start from the policy, hold its observation statistics, train the new critic alone first.
        --set train.critic_warmup_epochs=10 --set train.initial_log_std=-1.8 --set train.max_learning_rate=5e-4
        --set train.update_observation_statistics=false
        # Body rates up to 6 rad/s instead of 3: the actor's rate outputs halved, so it starts
        # commanding what it commanded; at 3 rad/s a false alarm kept the airframe turning back
        # at the limit for 0.4 s.
        --set action.max_body_rate_rad_s=6 --set train.rescale_initial_policy_actions=true
        # The reward follows the RMSE (k_e = 3, capped at 1 m); 80 % of the episodes one nominal
        # 10 ms shot, the rest bursts of long and strong ones; a lead error of ±0.03 s, not ±0.1 s.
        --set reward.squared_error_weight_per_m2=3.0 --set reward.squared_error_cap_m=1.0
        --set disturbance.0.config.duration_s=0.01 --set disturbance.0.config.nominal_probability=0.8
        --set "shot.lead_error_s=[-0.03,0.03]"
        # policy.pt trimmed at hover: the set point is where the actor commands hover.
        --set train.trim_hover=true)
echo "it_robust -> $out/it_robust" >&2
"$recoil" train scenarios/train_it_robust.toml --out "$out/it_robust" "${common[@]}" \
  --set train.initial_policy=policies/it_robust_from_scratch.pt
echo "i_robust -> $out/i_robust" >&2
"$recoil" train scenarios/train_i_robust.toml --out "$out/i_robust" "${common[@]}" \
  --set train.initial_policy=policies/i_robust_from_scratch.pt
echo "it_robust: $out/it_robust/policy.pt, i_robust: $out/i_robust/policy.pt" >&2
