#!/usr/bin/env bash
# recoil_policy.h carries what the policy was trained for, from the training
# scenario given to `recoil export --scenario`: header_values_check.c compares
# every constant with the values of scenarios/train_it_policy.toml written down
# by hand (hover thrust m g = 3.1 x 9.81 = 30.411 N, ...). Without --scenario
# the header says they are not recorded and defines none of them; the robust
# policy's header carries its training's noise, latency, faults and overrides.
set -euo pipefail
recoil=$1 source_dir=$2 cc=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
policies=$source_dir/scenarios/policies
cflags=(-std=c99 -pedantic -Wall -Wextra -Werror)

# --- with the training scenario: every constant as computed by hand ---
"$recoil" export "$policies/it_policy.pt" --scenario "$source_dir/scenarios/train_it_policy.toml" \
  --out "$work/it" --format c >"$work/it.txt"
cat "$work/it.txt"
grep -q 'hover thrust 30.411 N, 4 rotors, T_t 0.5 s' "$work/it.txt"
"$cc" "${cflags[@]}" -I "$work/it" "$source_dir/tests/deploy/header_values_check.c" -lm -o "$work/check"
"$work/check"
grep -q "^ \* From the scenario .*train_it_policy.toml ('train_it_policy'), no --set overrides" "$work/it/recoil_policy.h"
grep -q "rate_pid" "$work/it/recoil_policy.h"
# policy.onnx carries the same constants (metadata "recoil_constants": the header's #define lines).
"$recoil" export "$policies/it_policy.pt" --scenario "$source_dir/scenarios/train_it_policy.toml" \
  --out "$work/it_onnx" --format onnx >/dev/null
for line in '#define RECOIL_AIRFRAME_HOVER_THRUST_N 30.411' '#define RECOIL_LEAD_TIME_S 0.5' \
  '#define RECOIL_TRAINED_INITIAL_ROLL_RAD 0.6' '#define RECOIL_RATE_LOOP_KP_XY_PER_S 25.0'; do
  grep -aqF "$line" "$work/it_onnx/policy.onnx" || { echo "policy.onnx lacks: $line" >&2; exit 1; }
done

# --- without it: said plainly, and nothing defined that could be mistaken for a value ---
"$recoil" export "$policies/it_policy.pt" --out "$work/bare" --format c >/dev/null
grep -q '^#define RECOIL_TRAINING_SCENARIO_RECORDED 0$' "$work/bare/recoil_policy.h"
grep -q '^ \* NOT RECORDED in it_policy.pt: the airframe (mass, hover thrust, rotor layout,' "$work/bare/recoil_policy.h"
grep -q "Recorded in the policy file: trigger 'pulse' configured {level = 1.0}; disturbance 'recoil_impulse'" \
  "$work/bare/recoil_policy.h"
if grep -Eq '^#define RECOIL_(AIRFRAME|ROTOR|RATE_LOOP|LEAD|TRAINED|ACTION_LATENCY)_' "$work/bare/recoil_policy.h"; then
  echo "a header without the training scenario defines a training value" >&2
  exit 1
fi
if "$cc" "${cflags[@]}" -I "$work/bare" "$source_dir/tests/deploy/header_values_check.c" -lm -o "$work/bare_check" \
  2>"$work/bare_cc.txt"; then
  echo "the check compiled against a header without the training values" >&2
  exit 1
fi
grep -q 'RECOIL_AIRFRAME_MASS_KG' "$work/bare_cc.txt"

# --- the robust policy: its scenario plus the --set overrides of its fine-tuning stage ---
"$recoil" export "$policies/it_robust.pt" --scenario "$source_dir/scenarios/train_it_robust.toml" \
  --set action.max_body_rate_rad_s=6 --set "shot.lead_error_s=[-0.03,0.03]" --out "$work/robust" --format c >/dev/null
h=$work/robust/recoil_policy.h
for line in '#define RECOIL_POLICY_MAX_BODY_RATE_RAD_S 6.0' '#define RECOIL_ACTION_LATENCY_MIN_STEPS 0' \
  '#define RECOIL_ACTION_LATENCY_MAX_STEPS 2' '#define RECOIL_TRAINED_POSITION_NOISE_M 0.01' \
  '#define RECOIL_TRAINED_VELOCITY_NOISE_M_S 0.03' '#define RECOIL_TRAINED_ATTITUDE_NOISE 0.005' \
  '#define RECOIL_TRAINED_BODY_RATE_NOISE_RAD_S 0.03' '#define RECOIL_LEAD_ERROR_MIN_S -0.03' \
  '#define RECOIL_LEAD_ERROR_MAX_S 0.03' '#define RECOIL_FALSE_ALARM_PROBABILITY 0.2' \
  '#define RECOIL_UNANNOUNCED_PROBABILITY 0.2' '#define RECOIL_AIRFRAME_HOVER_THRUST_N 30.411'; do
  grep -qx "$line" "$h" || { echo "$h lacks: $line" >&2; exit 1; }
done
grep -q 'mass x \[0.8, 1.2\],' "$h"
grep -q "with --set action.max_body_rate_rad_s=6 --set shot.lead_error_s=\[-0.03,0.03\]," "$h"
grep -q "disturbance 'recoil_impulse+wind'" "$h"
echo "export header values: ok"
