#!/usr/bin/env bash
# `recoil rollout` interrupted by SIGINT leaves no *.partial.* file; a later
# rollout removes the ones a killed run left; a rollout whose output cannot
# fit in the free space is refused before it starts.
set -euo pipefail
recoil=$1 scenario=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
pid=
# Slow (100 physics sub-steps per step) but small: the first 4 MB flush comes after a second or so.
"$recoil" rollout "$scenario" --out "$dir/run" --set scenario.envs=16 --set scenario.episodes=20 \
  --set timing.physics_substeps=100 --set scenario.threads=1 > /dev/null 2> "$dir/err.txt" &
pid=$!
for _ in $(seq 1 300); do ls "$dir/run" 2>/dev/null | grep -q 'timeseries.csv.partial' && test -s "$dir/run"/timeseries.csv.partial.* && break; sleep 0.1; done
ls "$dir/run" | grep -q partial || { echo "no partial output to interrupt"; exit 1; }
kill -INT "$pid"
status=0; wait "$pid" || status=$?
pid=
test "$status" -eq 130 || { echo "exit $status, expected death by SIGINT (130)"; exit 1; }
test -z "$(ls "$dir/run")" || { echo "left behind:"; ls -la "$dir/run"; exit 1; }
echo "SIGINT: nothing left behind"

# A killed run's temporary file (its pid no longer runs) goes with the next rollout.
true & dead=$!; wait "$dead"
mkdir -p "$dir/run" && echo half > "$dir/run/timeseries.csv.partial.$dead"
"$recoil" rollout "$scenario" --out "$dir/run" --set scenario.envs=2 --set timing.episode_steps=50 > /dev/null 2>&1
test ! -e "$dir/run/timeseries.csv.partial.$dead"
test -s "$dir/run/timeseries.csv"
echo "stale partial: removed"

# 2^20 environments × 100 episodes × 1000 steps: about 42 TB, refused at once.
status=0
"$recoil" rollout "$scenario" --out "$dir/huge" --set scenario.envs=1048576 --set scenario.episodes=100 \
  > /dev/null 2> "$dir/err.txt" || status=$?
test "$status" -eq 1
grep -q '^recoil rollout: error: .*/huge/timeseries.csv: up to 104857600000 rows (envs × episodes × episode_steps), about 41.9 TB, but only [0-9.]* [kMGT]\?B are free there$' "$dir/err.txt"
# eval: the same check, on policies × episodes × episode_steps, before the work.
status=0
"$recoil" eval "$scenario" --policy a=plugin:position_hold --episodes 10000 --set timing.episode_steps=10000000 \
  --out "$dir/huge_eval" > /dev/null 2> "$dir/err_eval.txt" || status=$?
test "$status" -eq 1
grep -q '^recoil eval: error: .*/huge_eval/timeseries.csv: up to 100000000000 rows (policies × episodes × episode_steps), about 40 TB, but only [0-9.]* [kMGT]\?B are free there$' "$dir/err_eval.txt"
test ! -e "$dir/huge_eval"
test ! -e "$dir/huge"
echo "rollout output size: ok"
