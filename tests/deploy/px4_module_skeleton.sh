#!/usr/bin/env bash
# The PX4-module skeleton of an export (px4_module/): written with every file
# PX4's build needs and the statement that recoil does not compile it; its
# observation layout names the exported header's constants, which match the
# header's own layout comment; its pure-C part compiles as strict C99 with the
# host compiler against the exported header and gives the frames, history and
# rate set points worked out by hand (px4_observation_check.c).
set -euo pipefail
recoil=$1 source_dir=$2 cc=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
policy=$source_dir/scenarios/policies/it_policy.pt
cflags=(-std=c99 -pedantic -Wall -Wextra -Werror)

"$recoil" export "$policy" --scenario "$source_dir/scenarios/train_it_policy.toml" --out "$work/e" --format c >"$work/e.txt"
m=$work/e/px4_module
for f in README.md RecoilPolicy.hpp RecoilPolicy.cpp recoil_px4_observation.h recoil_px4_observation.c \
  CMakeLists.txt Kconfig msg/RecoilTrigger.msg recoil_policy.h recoil_policy.c; do
  test -s "$m/$f" || { echo "px4_module/$f missing" >&2; exit 1; }
  grep -q "$m/$f (" "$work/e.txt"
done
# The policy inside the module is the exported one.
cmp "$work/e/recoil_policy.h" "$m/recoil_policy.h"
cmp "$work/e/recoil_policy.c" "$m/recoil_policy.c"
# Said plainly: not compiled here.
grep -q '^\*\*Not compiled here.\*\*' "$m/README.md"
for f in RecoilPolicy.hpp RecoilPolicy.cpp CMakeLists.txt; do grep -q 'NOT COMPILED by recoil' "$m/$f"; done
# PX4's module pattern: the build files and the class.
grep -q 'px4_add_module(' "$m/CMakeLists.txt"
grep -q 'MAIN recoil_policy' "$m/CMakeLists.txt"
grep -q '^menuconfig MODULES_RECOIL_POLICY$' "$m/Kconfig"
grep -q 'class RecoilPolicy : public ModuleBase<RecoilPolicy>, public ModuleParams, public px4::ScheduledWorkItem' \
  "$m/RecoilPolicy.hpp"
grep -q 'ScheduleOnInterval(static_cast<uint32_t>(RECOIL_POLICY_DT_S \* 1e6 + 0.5))' "$m/RecoilPolicy.cpp"
for topic in vehicle_local_position vehicle_attitude vehicle_angular_velocity recoil_trigger vehicle_rates_setpoint \
  offboard_control_mode; do
  grep -q "ORB_ID($topic)" "$m/RecoilPolicy.hpp" || { echo "RecoilPolicy.hpp does not use $topic" >&2; exit 1; }
done
grep -q 'recoil_policy_act(_observation, action)' "$m/RecoilPolicy.cpp"

# The layout: each offset the header defines, the header's own comment at that index,
# and the module's code and documentation by the constant's name (no literal index).
h=$work/e/recoil_policy.h
for name in POSITION_ERROR:0..2 VELOCITY:3..5 ROTATION:6..14 BODY_RATE:15..17 TRIGGER:18; do
  constant=RECOIL_POLICY_OBS_${name%%:*} range=${name#*:}
  value=$(awk -v c="$constant" '$1 == "#define" && $2 == c {print $3}' "$h")
  test "$value" = "${range%%..*}" || { echo "$constant = '$value', the comment says [$range]" >&2; exit 1; }
  grep -Eq "^ \* +\[$range\] .*\($constant\)" "$h" || grep -Eq "^ \* +\[$range\] .*\($constant\):" "$h" \
    || { echo "the header's comment does not put $constant at [$range]" >&2; exit 1; }
  grep -q "$constant" "$m/recoil_px4_observation.c"
  grep -q "$constant" "$m/recoil_px4_observation.h"
  grep -q "$constant" "$m/README.md"
done
grep -q '^#define RECOIL_POLICY_FRAME_SIZE 19$' "$h"
if grep -En '(frame|observation)\[[0-9]' "$m/recoil_px4_observation.c"; then
  echo "recoil_px4_observation.c indexes the observation with a literal, not the header's constants" >&2
  exit 1
fi

# The pure-C part on the host, against the exported header and the policy.
sanitize=(-fsanitize=address,undefined -fno-sanitize-recover=all)
"$cc" "${cflags[@]}" "${sanitize[@]}" -I "$m" "$source_dir/tests/deploy/px4_observation_check.c" \
  "$m/recoil_px4_observation.c" "$m/recoil_policy.c" -lm -o "$work/check"
"$work/check"
# The history with two earlier frames (no shipped policy has any): the same code
# against the header with RECOIL_POLICY_HISTORY_STEPS 2 and 57 observation floats.
mkdir "$work/h2"
sed -e 's/^#define RECOIL_POLICY_OBS_SIZE 19$/#define RECOIL_POLICY_OBS_SIZE 57/' \
  -e 's/^#define RECOIL_POLICY_HISTORY_STEPS 0$/#define RECOIL_POLICY_HISTORY_STEPS 2/' "$m/recoil_policy.h" >"$work/h2/recoil_policy.h"
grep -q '^#define RECOIL_POLICY_OBS_SIZE 57$' "$work/h2/recoil_policy.h"
cp "$m/recoil_px4_observation.h" "$m/recoil_px4_observation.c" "$work/h2/"
"$cc" "${cflags[@]}" "${sanitize[@]}" -DCHECK_WITHOUT_POLICY -I "$work/h2" "$source_dir/tests/deploy/px4_observation_check.c" \
  "$work/h2/recoil_px4_observation.c" -lm -o "$work/check_h2"
"$work/check_h2"
# Without --scenario the C part still builds; the module itself refuses to (#error), rather than guess the airframe.
"$recoil" export "$policy" --out "$work/bare" --format c >/dev/null
"$cc" "${cflags[@]}" -c "$work/bare/px4_module/recoil_px4_observation.c" -o "$work/bare.o"
grep -q '^#if !RECOIL_TRAINING_SCENARIO_RECORDED$' "$work/bare/px4_module/RecoilPolicy.hpp"
grep -q 'does not carry the airframe' "$work/bare/px4_module/README.md"
echo "px4 module skeleton: ok"
