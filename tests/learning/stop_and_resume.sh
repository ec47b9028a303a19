#!/usr/bin/env bash
# `recoil train` stopped by SIGTERM finishes its epoch, writes a checkpoint and
# exits 0; `--resume` then carries on to the end and writes policy.pt.
set -euo pipefail
recoil=$1 scenario=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
small=(--set scenario.envs=16 --set scenario.threads=1 --set timing.episode_steps=100 --set 'train.hidden_sizes=[16, 16]'
       --set train.minibatch_size=256 --set train.epochs=100000 --set train.checkpoint_every=1000 --set train.threads=1)
"$recoil" train "$scenario" --out "$dir/run" --seed 5 "${small[@]}" 2> "$dir/err.txt" &
pid=$!
for _ in $(seq 1 300); do grep -q 'epoch 3/' "$dir/err.txt" 2>/dev/null && break; sleep 0.1; done
grep -q 'epoch 3/' "$dir/err.txt"
kill -TERM "$pid"
wait "$pid"  # set -e: a non-zero exit fails the test
grep -q 'stopped after epoch' "$dir/err.txt"
test -s "$dir/run/checkpoint.pt"
! ls "$dir/run"/*.partial.* 2>/dev/null  # nothing half-written left behind
stopped_at=$(tail -1 "$dir/run/train_log.csv" | cut -d, -f1)
echo "stopped after epoch $stopped_at"
# Resume for two more epochs: the log continues where it stopped.
"$recoil" train "$scenario" --out "$dir/run" --seed 5 --resume "${small[@]}" --set train.epochs=$((stopped_at + 2)) 2>> "$dir/err.txt"
test "$(tail -1 "$dir/run/train_log.csv" | cut -d, -f1)" -eq $((stopped_at + 2))
test -s "$dir/run/policy.pt"
echo "stop and resume: ok"
