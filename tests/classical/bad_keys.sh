#!/usr/bin/env bash
# Bad values of the classical controllers' keys: one line on stderr naming the
# key (with file:line when it comes from a scenario file), exit 1, no output.
set -euo pipefail
recoil=$1 source=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
paper=$source/scenarios/paper.toml

refused() {  # refused <expected text> <command...>
  local expected=$1
  shift
  if "$@" >"$out/stdout" 2>"$out/stderr"; then echo "accepted: $*"; exit 1; fi
  test "$(wc -l < "$out/stderr")" -eq 1 || { echo "not one line:"; cat "$out/stderr"; exit 1; }
  grep -qF -- "$expected" "$out/stderr" || { echo "expected '$expected' in:"; cat "$out/stderr"; exit 1; }
}

# Out of range, from a scenario file: file:line and the key.
cat > "$out/ah.toml" <<TOML
[policy]
plugin = "anticipating_hold"
[policy.config]
pre_acceleration_m_s2 = 25.0
TOML
refused "ah.toml:4: policy.config.pre_acceleration_m_s2: must be in [0, 20], got 25" "$recoil" validate "$out/ah.toml"
refused "policy.config.start_before_shot_s: must be in [0, 5], got -0.1" \
  "$recoil" validate "$paper" --set 'policy.plugin="anticipating_hold"' --set policy.config.start_before_shot_s=-0.1
# Keys that only make sense together: both named.
refused "accelerate_until_before_shot_s (0.600000) must be less than start_before_shot_s (0.500000)" \
  "$recoil" validate "$paper" --set 'policy.plugin="anticipating_hold"' --set policy.config.accelerate_until_before_shot_s=0.6
# The oracle's weights.
refused "policy.config.rate_input_weight_s2_per_rad2: must be in [1e-09, 1e+06], got 0" \
  "$recoil" validate "$paper" --set 'policy.plugin="lq_oracle"' --set policy.config.rate_input_weight_s2_per_rad2=0
# A policy file (NAME=file.toml) holds only [policy]; its keys are checked as any.
printf '[scenario]\nseed = 1\n' > "$out/not_policy.toml"
refused "only a [policy] table may be given, not 'scenario'" \
  "$recoil" eval "$paper" --policy X="$out/not_policy.toml" --episodes 1 --no-plots --out "$out/eval1"
test ! -e "$out/eval1"
printf '[policy]\nplugin = "anticipating_hold"\n[policy.config]\nlevel_until_after_shot_s = 3.0\n' > "$out/p.toml"
refused "policy.config.level_until_after_shot_s: must be in [-5, 1], got 3" \
  "$recoil" eval "$paper" --policy X="$out/p.toml" --episodes 1 --no-plots --out "$out/eval2"
test ! -e "$out/eval2"
# A bad value given with --policy is reported against --policy, not --set.
not_against_set() { if grep -qF -- "--set" "$out/stderr"; then echo "blames --set:"; cat "$out/stderr"; exit 1; fi; }
refused "--policy X=plugin:position_hold,position_gain_per_s2: policy.config.position_gain_per_s2: expected key=value" \
  "$recoil" eval "$paper" --policy X=plugin:position_hold,position_gain_per_s2 --episodes 1 --no-plots --out "$out/eval3"
not_against_set
test ! -e "$out/eval3"
printf '[policy]\nplugin = "position_hold"\n[policy.config]\nposition_gain_per_s2 = { x = 1.0 }\n' > "$out/table.toml"
refused "--policy X=$out/table.toml: $out/table.toml: policy.config.position_gain_per_s2: the value is a table" \
  "$recoil" eval "$paper" --policy X="$out/table.toml" --episodes 1 --no-plots --out "$out/eval4"
not_against_set
test ! -e "$out/eval4"
# The tuner's own options.
refused "--param pre_acceleration_m_s2=30,1,0,20: initial must lie in [min, max]" \
  "$recoil" tune "$paper" --plugin anticipating_hold --param pre_acceleration_m_s2=30,1,0,20 --log "$out/log.csv"
test ! -e "$out/log.csv"
# A candidate's keys are named by the option that gave them, not --set (tune
# prints what it searches first: one error line among its lines).
tune_refused() {  # tune_refused <expected text> <command...>
  local expected=$1
  shift
  if "$@" >"$out/stdout" 2>"$out/stderr"; then echo "accepted: $*"; exit 1; fi
  test "$(grep -c "error:" "$out/stderr")" -eq 1 || { echo "not one error:"; cat "$out/stderr"; exit 1; }
  grep -qF -- "$expected" "$out/stderr" || { echo "expected '$expected' in:"; cat "$out/stderr"; exit 1; }
}
tune_refused "recoil tune --fix pre_acceleratoin_m_s2=5: policy.config.pre_acceleratoin_m_s2: unknown key" \
  "$recoil" tune "$paper" --plugin anticipating_hold --fix pre_acceleratoin_m_s2=5 \
  --param pre_acceleration_m_s2=10,1,0,20 --episodes 1 --evaluations 2 --log "$out/log2.csv"
tune_refused "recoil tune --param start_before_shot_s: policy.config.start_before_shot_s: must be in [0, 5], got 7" \
  "$recoil" tune "$paper" --plugin anticipating_hold --param start_before_shot_s=7,1,0,10 --episodes 1 \
  --evaluations 2 --log "$out/log3.csv"
refused "--policy-set X: observation.history_stepz: unknown key" \
  "$recoil" eval "$paper" --policy X=plugin:position_hold --policy-set X:observation.history_stepz=1 --episodes 1 \
  --no-plots --out "$out/eval5"
echo ok
