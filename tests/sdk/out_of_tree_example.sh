#!/usr/bin/env bash
# Installs the SDK into a scratch prefix, builds plugins/examples/double_pulse_trigger
# against it as a plugin author would, runs the author's fixture test, and loads
# the plugin into the unchanged `recoil` binary of this build.
set -euo pipefail
build_dir=$1 source_dir=$2 recoil=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/plugins/examples/double_pulse_trigger" -B "$work/example" \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example" -j2 >/dev/null
ctest --test-dir "$work/example" --output-on-failure

plugin="$work/example/trigger_double_pulse.so"
listing=$("$recoil" plugins --plugin-path "$work/example")
grep "trigger *double_pulse *ABI 2 " <<<"$listing"
"$recoil" validate "$source_dir/scenarios/hover_one_shot.toml" --set "trigger.plugin=$plugin"
"$recoil" rollout "$source_dir/scenarios/hover_one_shot.toml" --out "$work/run" \
  --set "trigger.plugin=$plugin" --set scenario.envs=2
# The beeps reach the observation: both the "armed" and the "now" beep appear.
beeps=$(awk -F, 'NR > 1 && $1 == 0 && $21 == 1' "$work/run/timeseries.csv" | wc -l)
echo "env 0 observed $beeps steps of beeping"
test "$beeps" -eq 10  # two beeps of 0.05 s at 100 Hz
# The installed binary finds the installed plugins too.
"$work/prefix/bin/recoil" validate "$source_dir/scenarios/hover_one_shot.toml"
echo "out-of-tree SDK example: ok"
