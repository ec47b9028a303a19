#!/usr/bin/env bash
# `recoil eval` end to end: tables, per-episode rows, trajectories, report, and non-empty figures.
source "$(dirname "$0")/scratch_folder.sh"
recoil=$1 scenario=$2
"$recoil" eval "$scenario" --policy stiff=plugin:position_hold \
  --policy soft=plugin:position_hold,position_gain_per_s2=0.8 --episodes 3 --out "$out/eval" >/dev/null
head -1 "$out/eval/metrics.csv" | grep -q '^policy,episodes,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std'
test "$(wc -l < "$out/eval/metrics.csv")" -eq 3
test "$(wc -l < "$out/eval/episodes.csv")" -eq 7
head -1 "$out/eval/timeseries.csv" | grep -q '^policy,env,episode,step,t,px'
grep -q '^| stiff |' "$out/eval/report.md"
# The aim columns: over the episodes with a shot (every one here), in the table too.
head -1 "$out/eval/metrics.csv" | grep -q ',aim_error_deg,aim_error_deg_std,aim_elevation_deg,aim_elevation_deg_std,aim_azimuth_deg,aim_azimuth_deg_std,miss_m,miss_m_std,aim_episodes$'
grep -q ',3$' <(grep '^stiff,' "$out/eval/metrics.csv")
head -1 "$out/eval/episodes.csv" | grep -q ',lost,aim_error_deg,aim_elevation_deg,aim_azimuth_deg,miss_m$'
grep -q '| aim (deg) | miss at 10 m (m) |' "$out/eval/report.md"
grep -q '`aim_error_deg`' "$out/eval/columns.md"
# Legends print policy names as given: an underscore is not a subscript.
grep -q 'title "stiff" noenhanced' "$out/eval/plot_data/plots.gp"
for png in position_error actions snapshots aim_window; do
  test -s "$out/eval/$png.png"
  # a real PNG, not an empty canvas: well over the few hundred bytes of a blank image
  test "$(head -c 8 "$out/eval/$png.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a
  test "$(stat -c %s "$out/eval/$png.png")" -gt 10000
done
# Same command twice: identical numbers.
"$recoil" eval "$scenario" --policy stiff=plugin:position_hold \
  --policy soft=plugin:position_hold,position_gain_per_s2=0.8 --episodes 3 --out "$out/again" --no-plots >/dev/null
cmp "$out/eval/metrics.csv" "$out/again/metrics.csv"
cmp "$out/eval/timeseries.csv" "$out/again/timeseries.csv"
# A policy that loses the airframe (no attitude loop: the shot's 3 m/s is never
# taken back) is named as lost, and the others' curves set the ranges.
"$recoil" eval "$scenario" --policy stiff=plugin:position_hold \
  --policy lost=plugin:position_hold,attitude_gain_per_s=0 --episodes 1 --out "$out/lost" >/dev/null
test "$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "lost") c = i } $1 == "lost" { print $c }' "$out/lost/episodes.csv")" = 1
grep -q 'title "lost (lost at t = ' "$out/lost/plot_data/plots.gp"
# Snapshots: one row per policy, so that no airframe hides another; a lost
# airframe's panels say where it went instead of staying empty.
grep -q 'set multiplot layout 2,4 title .Side view' "$out/lost/plot_data/plots.gp"
grep -Eq "set label 1 '(out of view: x = |lost at t = )" "$out/lost/plot_data/plots.gp"
test "$(stat -c %s "$out/lost/position_error.png")" -gt 10000
echo "eval command: ok"
