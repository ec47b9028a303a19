#!/usr/bin/env bash
# The exported C of each shipped policy on a flight-controller-class target:
# arm-none-eabi-gcc for a Cortex-M7 with its double-precision FPU, warnings as
# errors. Reports flash (.text + .rodata of the object) and the stack of
# recoil_policy_act (-fstack-usage), and checks that the object needs nothing
# from outside but expf (libm): no allocation, no other library call.
set -euo pipefail
recoil=$1 source_dir=$2 arm_gcc=$3
if [ -z "$arm_gcc" ] || [ "$arm_gcc" = "RECOIL_ARM_GCC-NOTFOUND" ] || ! command -v "$arm_gcc" >/dev/null; then
  echo "arm-none-eabi-gcc not found (tools/bootstrap.sh installs Debian's gcc-arm-none-eabi)" >&2
  exit 1
fi
arm_size=$(dirname "$arm_gcc")/arm-none-eabi-size
arm_nm=$(dirname "$arm_gcc")/arm-none-eabi-nm
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c99 -Wall -Werror -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -O2)
echo "$("$arm_gcc" --version | head -1); flags: ${flags[*]}"
echo "| policy | flash: .text + .rodata (bytes) | stack of recoil_policy_act (bytes) |"
echo "|---|---|---|"
for name in nominal i_policy it_policy; do
  dir="$work/$name"
  "$recoil" export "$source_dir/scenarios/policies/$name.pt" --out "$dir" --format c >/dev/null
  (cd "$dir" && "$arm_gcc" "${flags[@]}" -fstack-usage -c recoil_policy.c -o recoil_policy.o)
  # Sections of the object (SysV format: name size address).
  text=$("$arm_size" -A "$dir/recoil_policy.o" | awk '$1 ~ /^\.text/ {s += $2} END {print s + 0}')
  rodata=$("$arm_size" -A "$dir/recoil_policy.o" | awk '$1 ~ /^\.rodata/ {s += $2} END {print s + 0}')
  data=$("$arm_size" -A "$dir/recoil_policy.o" | awk '$1 ~ /^\.(data|bss)/ {s += $2} END {print s + 0}')
  # recoil_policy.su: "recoil_policy.c:LINE:COL:recoil_policy_act<TAB>BYTES<TAB>static"
  stack_line=$(grep 'recoil_policy_act' "$dir/recoil_policy.su")
  stack=$(awk -F'\t' '{print $2}' <<<"$stack_line")
  kind=$(awk -F'\t' '{print $3}' <<<"$stack_line")
  echo "| $name | $((text + rodata)) ($text + $rodata) | $stack ($kind) |"
  test "$data" -eq 0          # no mutable state: all weights are const
  test "$kind" = "static"     # a bound known at compile time
  test "$stack" -lt 2048
  # 19 -> 64 -> 64 -> 3 is 5 635 weights and biases, plus 2 x 19 normaliser floats: all in rodata.
  test "$rodata" -ge $(((5635 + 38) * 4))
  undefined=$("$arm_nm" -u "$dir/recoil_policy.o" | awk '{print $2}' | sort -u | tr '\n' ' ')
  if [ "$undefined" != "expf " ]; then
    echo "$name: unexpected outside symbols: $undefined" >&2
    exit 1
  fi
  "$arm_nm" "$dir/recoil_policy.o" | grep -q ' T recoil_policy_act$'
  # The PX4 module's pure-C part (frames, history, rate set point) builds for the target as well.
  (cd "$dir/px4_module" && "$arm_gcc" "${flags[@]}" -c recoil_px4_observation.c -o recoil_px4_observation.o)
done
echo "cortex-m7 build: ok"
