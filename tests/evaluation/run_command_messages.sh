#!/usr/bin/env bash
# `recoil run` names itself in its messages ("recoil run: note: ...", never
# "recoil eval:"), and says when a robustness-suite policy is the same as an
# evaluated one and is therefore flown once.
#   run_command_messages.sh RECOIL SCENARIO
source "$(dirname "$0")/scratch_folder.sh"
recoil=$1 scenario=$2

cat >"$out/suite.toml" <<'TOML'
[suite]
name = "tiny"
episodes = 1
[[suite.policy]]
name = "hold"
file = "plugin:position_hold"
[[condition]]
name = "paper protocol"
set = []
TOML
{ cat "$scenario"; printf '\n[eval]\nepisodes = 1\nrobustness_suite = "%s"\n[[eval.policy]]\nname = "hold"\nfile = "plugin:position_hold"\n' "$out/suite.toml"; } \
  >"$out/run.toml"
# One episode longer than a page holds: the note that no page is written.
"$recoil" run "$out/run.toml" --set timing.episode_steps=60000 --out "$out/r" >/dev/null 2>"$out/stderr"
grep -q "^recoil run: note: no replay.html or episodes.mcap: one episode of every policy holds 60000 samples" "$out/stderr" \
  || { cat "$out/stderr"; exit 1; }
if grep -q "recoil eval" "$out/stderr"; then echo "recoil run spoke as recoil eval:"; cat "$out/stderr"; exit 1; fi
grep -qF "robustness suite: $out/suite.toml:5: suite.policy[0].name: 'hold' is flown once: the evaluation flies the same policy" "$out/stderr" \
  || { cat "$out/stderr"; exit 1; }
test -s "$out/r/robustness.csv"
test "$(grep -c '^hold,' "$out/r/robustness.csv")" -eq 1  # flown once
echo "run command messages: ok"
