#!/usr/bin/env bash
# `recoil export` end to end: a good export lists its files and compiles as
# strict C99 with no dependency beyond libm; every kind of bad input is one
# line "recoil export: error: ...", exit 1, and no export left looking complete.
set -euo pipefail
recoil=$1 source_dir=$2 cc=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
policy="$source_dir/scenarios/policies/it_policy.pt"

# --- a good export ---
"$recoil" export "$policy" --out "$work/good" >"$work/good.txt"
for f in recoil_policy.h recoil_policy.c recoil_policy_plugin.cpp CMakeLists.txt policy.onnx; do
  test -s "$work/good/$f"
  grep -q "$work/good/$f (" "$work/good.txt"
done
test -z "$(find "$work/good" -name '*.partial.*')"
# The header is generated from what the .pt holds.
grep -q '^#define RECOIL_POLICY_OBS_SIZE 19$' "$work/good/recoil_policy.h"
grep -q '^#define RECOIL_POLICY_HISTORY_STEPS 0$' "$work/good/recoil_policy.h"
grep -q '^#define RECOIL_POLICY_OBSERVES_TRIGGER 1$' "$work/good/recoil_policy.h"
grep -q '^#define RECOIL_POLICY_DT_S 0.01$' "$work/good/recoil_policy.h"
grep -q '^#define RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N 30.0$' "$work/good/recoil_policy.h"
grep -q "Trained on: scenario 'train_it_policy'" "$work/good/recoil_policy.h"
grep -q '^void recoil_policy_act(const float observation\[RECOIL_POLICY_OBS_SIZE\],' "$work/good/recoil_policy.h"
# Strict C99, and the only outside symbol it needs is expf from <math.h>: no allocation, no libc.
"$cc" -std=c99 -pedantic -Wall -Wextra -Werror -O2 -c "$work/good/recoil_policy.c" -o "$work/good.o"
undefined=$(nm -u "$work/good.o" | awk '{print $2}' | sort -u | tr '\n' ' ')
echo "undefined symbols of recoil_policy.o: $undefined"
test "$undefined" = "expf "
# Only the formats asked for.
"$recoil" export "$policy" --out "$work/onnx_only" --format onnx >/dev/null
test "$(ls "$work/onnx_only" | tr '\n' ' ')" = "policy.onnx provenance.toml "
"$recoil" export "$policy" --out "$work/c_only" --format c --name my_policy >/dev/null
test ! -e "$work/c_only/policy.onnx"
grep -q 'recoil_add_plugin(my_policy KIND policy' "$work/c_only/CMakeLists.txt"

# --- bad input ---
# expect_error NAME OUT_DIR ARGS...: exit 1, exactly one stderr line of the form, nothing left in OUT_DIR.
expect_error() {
  local name=$1 out=$2
  shift 2
  local status=0
  "$recoil" export "$@" 2>"$work/$name.err" >/dev/null || status=$?
  echo "$name: exit $status: $(cat "$work/$name.err")"
  test "$status" -eq 1
  test "$(wc -l <"$work/$name.err")" -eq 1
  grep -q '^recoil export: error: ' "$work/$name.err"
  if [ -d "$out" ]; then test -z "$(find "$out" -type f)"; fi
}
echo "not a policy" >"$work/text.pt"
expect_error not_a_policy "$work/o1" "$work/text.pt" --out "$work/o1"
grep -q 'text.pt' "$work/not_a_policy.err"
head -c 9000 "$policy" >"$work/truncated.pt"
expect_error truncated "$work/o2" "$work/truncated.pt" --out "$work/o2"
# One byte of the weights flipped: the archive still reads, the checksum does not match.
cp "$policy" "$work/corrupt.pt"
size=$(stat -c %s "$work/corrupt.pt")
printf '\x55' | dd of="$work/corrupt.pt" bs=1 seek=$((size / 2)) conv=notrunc status=none
cmp -s "$policy" "$work/corrupt.pt" && exit 1
expect_error corrupt "$work/o3" "$work/corrupt.pt" --out "$work/o3"
expect_error missing "$work/o4" "$work/no_such_policy.pt" --out "$work/o4"
expect_error unknown_format "$work/o5" "$policy" --out "$work/o5" --format tflite
grep -q "unknown format 'tflite'" "$work/unknown_format.err"
expect_error bad_name "$work/o6" "$policy" --out "$work/o6" --name 'Bad-Name'
# Output folders that cannot be written (the tests may run as root: use places root cannot write either).
touch "$work/a_file"
expect_error out_is_a_file "$work/a_file" "$policy" --out "$work/a_file"
expect_error out_under_a_file "$work/a_file/sub" "$policy" --out "$work/a_file/sub"
expect_error out_in_proc /proc/recoil_export_test "$policy" --out /proc/recoil_export_test
# A file that cannot be put in place (a folder named policy.onnx is in the way):
# the C files written before it are removed again.
mkdir -p "$work/o7/policy.onnx"
expect_error blocked "$work/o7" "$policy" --out "$work/o7"
test "$(ls -A "$work/o7")" = "policy.onnx"
# The training scenario: missing, or not the one the policy was trained in (each checked
# against what the policy file records), or --set without it.
expect_error no_scenario "$work/o8" "$policy" --out "$work/o8" --scenario "$work/no_such_scenario.toml"
grep -q 'no_such_scenario.toml' "$work/no_scenario.err"
expect_error robust_without_its_sets "$work/o9" "$source_dir/scenarios/policies/it_robust.pt" --out "$work/o9" \
  --scenario "$source_dir/scenarios/train_it_robust.toml"
grep -q 'train_it_robust.toml: action.max_body_rate_rad_s = 3, but .*it_robust.pt was trained with 6' \
  "$work/robust_without_its_sets.err"
expect_error trigger_differs "$work/o10" "$source_dir/scenarios/policies/i_policy.pt" --out "$work/o10" \
  --scenario "$source_dir/scenarios/train_it_policy.toml"
grep -q "trigger.plugin = 'pulse', but .*i_policy.pt was trained with no trigger" "$work/trigger_differs.err"
expect_error set_without_scenario "$work/o11" "$policy" --out "$work/o11" --set mass_kg=3
grep -q -- '--scenario FILE' "$work/set_without_scenario.err"
# A failed export leaves an earlier complete one untouched.
cp -r "$work/good" "$work/good_before"
expect_error over_good "$work/none" "$work/truncated.pt" --out "$work/good"
diff -r "$work/good_before" "$work/good"
echo "export command: ok"
