#!/usr/bin/env bash
# `recoil rollout` interrupted by SIGINT and `recoil eval` by SIGTERM exit 4
# (interrupted, as train and sweep) and leave no *.partial.* file; a later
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
test "$status" -eq 4 || { echo "exit $status, expected 4 (interrupted, as train and sweep)"; exit 1; }
grep -qx 'recoil rollout: interrupted by SIGINT: stopped, its temporary files removed' "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
test -z "$(ls "$dir/run")" || { echo "left behind:"; ls -la "$dir/run"; exit 1; }
echo "SIGINT: exit 4, nothing left behind"

# eval, stopped by SIGTERM while it flies its episodes (~20 s of work): the same.
"$recoil" eval "$scenario" --policy a=plugin:position_hold --episodes 200 --no-plots --out "$dir/eval" \
  --set timing.physics_substeps=100 --set scenario.threads=1 > /dev/null 2> "$dir/err.txt" &
pid=$!
# It prints nothing until it has flown them all; its first temporary file says it is at work (and that
# its stop handler is in place: a fixed sleep of 2 s sent the signal before it was, on a loaded machine).
for _ in $(seq 1 600); do ls "$dir/eval" 2>/dev/null | grep -q '\.partial\.' && break; sleep 0.1; done
kill -0 "$pid" || { echo "eval ended before the signal"; exit 1; }
ls "$dir/eval" | grep -q '\.partial\.' || { echo "no partial eval output to interrupt"; exit 1; }
kill -TERM "$pid"
status=0; wait "$pid" || status=$?
pid=
test "$status" -eq 4 || { echo "eval: exit $status, expected 4 (interrupted)"; exit 1; }
grep -qx 'recoil eval: interrupted by SIGTERM: stopped, its temporary files removed' "$dir/err.txt" || { cat "$dir/err.txt"; exit 1; }
! ls "$dir/eval" 2>/dev/null | grep -q partial || { echo "eval left behind:"; ls -la "$dir/eval"; exit 1; }
test ! -e "$dir/eval/metrics.csv" || { echo "eval wrote results after SIGTERM"; exit 1; }
echo "eval SIGTERM: exit 4, no temporary file left behind"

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
