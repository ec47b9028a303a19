#!/usr/bin/env bash
# `recoil identify` on the two real PX4 logs prints the hover thrust, the IMU
# noise and the rate response, each with its window or with why the log cannot
# give it, and what it finds is plausible: IMU noise of a real IMU (gyro
# 1e-4 … 0.1 rad/s, accelerometer 1e-3 … 1 m/s²), a hover thrust in (0, 1).
# Neither log holds a stretch where the rate loop flies (sample.ulg is never
# armed; sample_log_small.ulg's body rates never move), so the rate response
# must be reported as not found, with the reason, not as a number.
#   identify_real_logs.sh RECOIL SOURCE_DIR
set -euo pipefail
recoil=$1 src=$2
fail() { echo "FAIL: $*"; exit 1; }
for log in sample.ulg sample_log_small.ulg; do
  out=$("$recoil" identify "$src/tests/fixtures/px4_logs/$log" --mass 1.5)
  echo "$out"
  for name in "hover thrust" "gyro noise" "accelerometer noise" "rate latency" "rate time constant"; do
    line=$(grep "^$name " <<<"$out") || fail "$log: no '$name' line"
    grep -Eq "± .*t = [0-9.]+ … [0-9.]+ s|not found: .+" <<<"$line" || fail "$log: '$name' without a window or a reason: $line"
  done
  value() { grep "^$1 " <<<"$out" | awk '{for (i = 1; i <= NF; ++i) if ($(i + 1) == "±") {print $i; exit}}'; }
  awk -v g="$(value "gyro noise")" -v a="$(value "accelerometer noise")" \
    'BEGIN {exit !(g > 1e-4 && g < 0.1 && a > 1e-3 && a < 1)}' || fail "$log: implausible IMU noise"
  h=$(value "hover thrust")
  [ -z "$h" ] || awk -v h="$h" 'BEGIN {exit !(h > 0 && h < 1)}' || fail "$log: implausible hover thrust $h"
  grep -q "^rate latency .*not found: " <<<"$out" || fail "$log: a rate response from a log where the rate loop never flies"
done
grep -q "^hover thrust .*not found: " <<<"$("$recoil" identify "$src/tests/fixtures/px4_logs/sample.ulg")" ||
  fail "sample.ulg (never armed): a hover thrust"
echo "identify: both real logs reported with windows or reasons"
