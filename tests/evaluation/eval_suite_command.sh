#!/usr/bin/env bash
# `recoil eval --suite` end to end: the evaluation plus the suite's CSV, table,
# heat map and report section; a used folder keeps no result of its earlier
# run; a suite with a bad condition fails before any
# work with the condition's file:line, and leaves no folder behind.
source "$(dirname "$0")/scratch_folder.sh"
recoil=$1 scenario=$2
cat > "$out/suite.toml" <<'TOML'
[suite]
name = "small"
episodes = 2
seed = 9
[[condition]]
name = "as is"
set = []
[[condition]]
name = "false alarm"
set = ["shot.false_alarm_probability=1.0"]
[[condition]]
name = "wind 5 m/s"
set = ["disturbance.1.plugin=wind", "disturbance.1.config.speed_min_m_s=5.0", "disturbance.1.config.speed_max_m_s=5.0"]
TOML
"$recoil" eval "$scenario" --policy hold=plugin:position_hold --episodes 2 --suite "$out/suite.toml" \
  --out "$out/eval" > "$out/stdout.txt"
test "$(wc -l < "$out/eval/robustness.csv")" -eq 4
grep -q '^hold,false alarm,2,' "$out/eval/robustness.csv"
grep -q '^| wind 5 m/s |' "$out/eval/robustness.md"
grep -q '^## Robustness' "$out/eval/report.md"
grep -q 'Robustness, ‖p‖ (m) per condition' "$out/stdout.txt"
test "$(head -c 8 "$out/eval/robustness.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a
grep -q '^## robustness.csv$' "$out/eval/columns.md"
# --no-plots: the tables, no heat map.
"$recoil" eval "$scenario" --policy hold=plugin:position_hold --episodes 2 --no-plots --suite "$out/suite.toml" \
  --out "$out/tables" > /dev/null
test -s "$out/tables/robustness.csv"
test ! -e "$out/tables/robustness.png"
# Without the shot position_hold strays less than with it; the wind moves it otherwise than no wind.
awk -F, '$2 == "as is" { a = $7 } $2 == "false alarm" { f = $7 } $2 == "wind 5 m/s" { w = $7 }
         END { if (!(f < a) || w == a) exit 1 }' "$out/eval/robustness.csv"

# The same folder again, without the suite, figures or that policy: nothing of
# the earlier run is left for a reader to take for this one's; other files stay.
test -e "$out/eval/robustness.png" && test -e "$out/eval/position_error.png" && test -e "$out/eval/scenario.hold.toml"
echo mine > "$out/eval/notes.txt"
"$recoil" eval "$scenario" --policy other=plugin:position_hold --episodes 2 --no-plots --out "$out/eval" > /dev/null
for stale in robustness.csv robustness.md robustness.png position_error.png replay.html scenario.hold.toml; do
  if [ -e "$out/eval/$stale" ]; then echo "a stale $stale survived the second evaluation"; exit 1; fi
done
grep -q '^other,' "$out/eval/metrics.csv"
test -s "$out/eval/scenario.other.toml"
test "$(cat "$out/eval/notes.txt")" = mine
if grep -q 'robustness' "$out/eval/columns.md"; then echo "columns.md still describes robustness.csv"; exit 1; fi

printf '[[condition]]\nname = "typo"\nset = ["shot.false_alarm_probabilty=1.0"]\n' > "$out/bad.toml"
if "$recoil" eval "$scenario" --policy hold=plugin:position_hold --suite "$out/bad.toml" --out "$out/bad" 2> "$out/err.txt"; then
  echo "a suite with a misspelt key was accepted"; exit 1
fi
grep -q "bad.toml:1: condition 'typo'" "$out/err.txt"
test ! -e "$out/bad"
echo ok
