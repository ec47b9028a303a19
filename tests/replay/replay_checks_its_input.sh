#!/usr/bin/env bash
# `recoil replay` of a run folder whose files were damaged: an episodes.csv it
# cannot read is refused naming the file and line (no page: the lost marks
# would be lost), and positions that are not finite are drawn up to the row
# before, with a warning naming the policy, the episode and the step.
#   replay_checks_its_input.sh RECOIL SCENARIO
set -euo pipefail
recoil=$1 scenario=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

"$recoil" eval "$scenario" --set timing.episode_steps=60 --policy hold=plugin:position_hold --episodes 2 \
  --out "$out/run" --no-plots >/dev/null 2>&1
cp -r "$out/run" "$out/clean"
header=$(head -1 "$out/run/episodes.csv")
columns=$(awk -F, 'NR == 1 {print NF}' "$out/run/episodes.csv")

# refused WHAT: exit 1, one "recoil replay: error: ...WHAT..." line, no page.
refused() {
  if "$recoil" replay "$out/run" >/dev/null 2>"$out/stderr"; then echo "expected a refusal for $1"; exit 1; fi
  test "$(wc -l <"$out/stderr")" -eq 1 || { cat "$out/stderr"; exit 1; }
  grep -qF "recoil replay: error: $out/run/episodes.csv:$1" "$out/stderr" || { echo "expected '$1' in:"; cat "$out/stderr"; exit 1; }
  test ! -e "$out/run/replay.html"
  test -z "$(find "$out/run" -name '*.partial.*')"
}
printf 'garbage\n\x01\x02 not a csv\n' >"$out/run/episodes.csv"
refused "1: the header is not episodes.csv's"
{ echo "$header"; echo "hold,0,1,2"; } >"$out/run/episodes.csv"
refused "2: 4 columns, expected $columns"
{ echo "$header"; sed -n 2p "$out/clean/episodes.csv" | sed 's/^hold,0,/hold,zero,/'; } >"$out/run/episodes.csv"
refused "2: 'zero' is not a number"
cp "$out/clean/episodes.csv" "$out/run/episodes.csv"

# Episode 1 goes to nan from step 20 (px) and episode 0 to inf from step 45 (pz).
awk -F, -v OFS=, 'NR > 1 && $2 == 1 && $4 >= 20 {$6 = "nan"} NR > 1 && $2 == 0 && $4 >= 45 {$8 = "inf"} {print}' \
  "$out/clean/timeseries.csv" >"$out/run/timeseries.csv"
"$recoil" replay "$out/run" >"$out/stdout" 2>"$out/stderr"
grep -qF "recoil replay: warning: $out/run/timeseries.csv: policy hold episode 1: position not finite from step 20 (40 of its 60 rows); the page draws the episode up to the step before" "$out/stderr" \
  || { cat "$out/stderr"; exit 1; }
grep -qF "policy hold episode 0: position not finite from step 45 (15 of its 60 rows)" "$out/stderr" || { cat "$out/stderr"; exit 1; }
test "$(grep -c warning "$out/stderr")" -eq 2
test -s "$out/run/replay.html"
# The clean folder: no warning.
"$recoil" replay "$out/clean" >/dev/null 2>"$out/stderr"
test ! -s "$out/stderr" || { cat "$out/stderr"; exit 1; }
echo "replay checks its input: ok"
