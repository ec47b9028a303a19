#!/usr/bin/env bash
# `recoil train` stopped by SIGTERM finishes its epoch, writes a checkpoint and
# exits 4 (interrupted) without a policy.pt, so the folder does not look
# finished; `--resume` then carries on to the end and writes policy.pt.
set -euo pipefail
recoil=$1 scenario=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
small=(--set scenario.envs=16 --set scenario.threads=1 --set timing.episode_steps=100 --set shot.fire_time_min_s=0.2
       --set shot.fire_time_max_s=0.4 --set 'train.hidden_sizes=[16, 16]'
       --set train.minibatch_size=256 --set train.epochs=100000 --set train.checkpoint_every=1000 --set train.threads=1)
"$recoil" train "$scenario" --out "$dir/run" --seed 5 "${small[@]}" 2> "$dir/err.txt" &
pid=$!
for _ in $(seq 1 300); do grep -q 'epoch 3/' "$dir/err.txt" 2>/dev/null && break; sleep 0.1; done
grep -q 'epoch 3/' "$dir/err.txt"
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
test "$status" -eq 4 || { echo "exit $status after SIGTERM, expected 4 (interrupted)"; cat "$dir/err.txt"; exit 1; }
grep -q 'interrupted after epoch' "$dir/err.txt"
test -s "$dir/run/checkpoint.pt"
test ! -e "$dir/run/policy.pt"           # not finished: no result that eval or a sweep could take
test -s "$dir/run/policy_unfinished.pt"  # the latest weights, under a name that says so
! ls "$dir/run"/*.partial* 2>/dev/null  # nothing half-written left behind
stopped_at=$(tail -1 "$dir/run/train_log.csv" | cut -d, -f1)
echo "stopped after epoch $stopped_at"
# Resume for two more epochs: the log continues where it stopped.
"$recoil" train "$scenario" --out "$dir/run" --seed 5 --resume "${small[@]}" --set train.epochs=$((stopped_at + 2)) 2>> "$dir/err.txt"
test "$(tail -1 "$dir/run/train_log.csv" | cut -d, -f1)" -eq $((stopped_at + 2))
test -s "$dir/run/policy.pt"
test ! -e "$dir/run/policy_unfinished.pt"
echo "stop and resume: ok"
