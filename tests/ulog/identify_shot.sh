#!/usr/bin/env bash
# A log recoil wrote itself (rollout --ulog) with one known shot (tests/ulog/
# shot_1khz.toml: −1000 N for 10 ms, at 1 kHz) plus noise on the gyro (0.01
# rad/s) and the accelerometer (0.5 m/s²): `recoil identify` finds the impulse
# within 5 % of the one timeseries.csv holds (Σ fd_x dt) and the duration
# within 2 ms of 10 ms; and the noise it reports is the noise put in, within 10 %.
#   identify_shot.sh RECOIL SOURCE_DIR WORK_DIR
set -euo pipefail
recoil=$1 src=$2 work=$3/identify_shot
rm -rf "$work" && mkdir -p "$work"
"$recoil" rollout "$src/tests/ulog/shot_1khz.toml" --out "$work/run" --ulog --ulog-accel-noise 0.5 >/dev/null
out=$("$recoil" identify "$work"/run/ulog/*.ulg --mass 3.1 --policy-dt 0.001)
echo "$out"
value() { grep "^$1 " <<<"$out" | awk '{for (i = 1; i <= NF; ++i) if ($(i + 1) == "±") {print $i; exit}}'; }
true_impulse=$(awk -F, 'NR > 1 {s += $22 * 0.001} END {printf "%.9g", s}' "$work/run/timeseries.csv")
[ "$(grep -c "^shot [0-9]* impulse" <<<"$out")" = 1 ] || { echo "FAIL: not exactly one shot found"; exit 1; }
awk -v j="$(value "shot 1 impulse")" -v t="$true_impulse" -v d="$(value "shot 1 duration")" \
    -v g="$(value "gyro noise")" -v a="$(value "accelerometer noise")" 'BEGIN {
  e = (j - t) / t; if (e < 0) e = -e
  printf "impulse %.5g N s (true %.5g, %.2f %%), duration %.4g ms (true 10 ms)\n", j, t, 100 * e, d
  if (e > 0.05) {print "FAIL: impulse off by more than 5 %"; exit 1}
  if (d < 8 || d > 12) {print "FAIL: duration off by more than 2 ms"; exit 1}
  if (g < 0.009 || g > 0.011 || a < 0.45 || a > 0.55) {print "FAIL: the noise put in is not the noise found"; exit 1}
}'
