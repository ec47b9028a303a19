#!/usr/bin/env bash
# `recoil tune` on the paper protocol (2 episodes, 10 candidates a search):
# - objective p_x alone trades p_z away (its winner's p_z is over 0.08 m);
#   under --constraint p_z<=0.08 the winner keeps it, and flown again by
#   `recoil eval` it still does;
# - the tuned policy file flies: `recoil eval --policy NAME=policy.toml` on
#   the same episodes gives the p_x and p_z the search logged for its winner;
# - --log's folder is made when missing;
# - a constraint no candidate keeps: exit 1, the log written, no policy file.
set -euo pipefail
recoil=$1 source=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
paper=$source/scenarios/paper.toml
search=("$recoil" tune "$paper" --plugin anticipating_hold --episodes 2 --evaluations 10 --objective p_x
  --fix level_until_after_shot_s=-1 --param pre_acceleration_m_s2=6,2,0,20 --param start_before_shot_s=0.3,0.1,0.05,0.5)

# The log's columns by name; the winner is the row of the lowest score: the
# lowest objective among the rows of violation 0.
column() { head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }
winner() {  # winner <log> <column>: the winner's value
  local log=$1 objective violation value
  objective=$(column "$log" objective) violation=$(column "$log" violation) value=$(column "$log" "$2")
  awk -F, -v o="$objective" -v v="$violation" -v c="$value" \
    'NR > 1 && $v == 0 && (best == "" || $o < best) { best = $o; x = $c } END { print x }' "$log"
}
metric() {  # metric <eval folder> <column>: the policy's mean
  local c
  c=$(column "$1/metrics.csv" "$2")
  awk -F, -v c="$c" 'NR == 2 { print $c }' "$1/metrics.csv"
}
same() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; exit !(d < 1e-12 && d > -1e-12) }' || { echo "$3: $1 != $2"; exit 1; }; }
at_most() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }' || { echo "$3: $1 > $2"; exit 1; }; }

# p_x alone.
"${search[@]}" --log "$out/free/new/log.csv" >"$out/free.stdout" 2>"$out/free.stderr" || { cat "$out/free.stderr"; exit 1; }
test -s "$out/free/new/log.csv" && test -s "$out/free/new/provenance.toml" && test -s "$out/free/new/policy.toml"
free_pz=$(winner "$out/free/new/log.csv" p_z_m)
awk -v z="$free_pz" 'BEGIN { exit !(z > 0.08) }' || { echo "p_x alone did not trade p_z: p_z $free_pz"; exit 1; }
grep -q '^plugin = "anticipating_hold"$' "$out/free/new/policy.toml"

# The written policy flies: eval on the same episodes gives what the search logged.
"$recoil" eval "$paper" --policy tuned="$out/free/new/policy.toml" --episodes 2 --no-plots --out "$out/free_eval" \
  >/dev/null 2>"$out/eval.stderr" || { cat "$out/eval.stderr"; exit 1; }
same "$(metric "$out/free_eval" p_x)" "$(winner "$out/free/new/log.csv" p_x_m)" "p_x of the flown policy file"
same "$(metric "$out/free_eval" p_z)" "$free_pz" "p_z of the flown policy file"

# p_x subject to p_z <= 0.08: the winner keeps it, in the search and flown again.
"${search[@]}" --constraint "p_z<=0.08" --log "$out/bound/log.csv" --out "$out/bound/tuned.toml" \
  >"$out/bound.stdout" 2>"$out/bound.stderr" || { cat "$out/bound.stderr"; exit 1; }
grep -qF "constraint p_z ≤ 0.08: " "$out/bound.stdout" && grep -qF "(kept)" "$out/bound.stdout"
at_most "$(winner "$out/bound/log.csv" p_z_m)" 0.08 "the constrained winner's p_z"
test ! -e "$out/bound/policy.toml"
"$recoil" eval "$paper" --policy tuned="$out/bound/tuned.toml" --episodes 2 --no-plots --out "$out/bound_eval" \
  >/dev/null 2>"$out/eval.stderr" || { cat "$out/eval.stderr"; exit 1; }
at_most "$(metric "$out/bound_eval" p_z)" 0.08 "the constrained winner's p_z flown again"
same "$(metric "$out/bound_eval" p_x)" "$(winner "$out/bound/log.csv" p_x_m)" "p_x of the constrained policy file"

# No candidate keeps p_z <= 0.001: exit 1 and one error line, the log kept, no policy file.
if "${search[@]}" --constraint "p_z<=0.001" --log "$out/none/log.csv" >"$out/none.stdout" 2>"$out/none.stderr"; then
  echo "accepted an infeasible search"
  exit 1
fi
test "$(grep -c "error:" "$out/none.stderr")" -eq 1 || { cat "$out/none.stderr"; exit 1; }
grep -qF "no candidate of 10 kept every --constraint" "$out/none.stderr"
grep -qF "least infeasible of 10" "$out/none.stdout"
test "$(wc -l < "$out/none/log.csv")" -eq 11
test ! -e "$out/none/policy.toml"
echo ok
