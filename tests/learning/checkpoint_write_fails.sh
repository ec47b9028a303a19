#!/usr/bin/env bash
# A checkpoint that cannot be written (here: past a file-size limit, which
# fails write(2) as a full disk does) is a one-line error and exit 1, not an
# abort; the last good checkpoint is kept and nothing half-written is left.
set -euo pipefail
recoil=$1 scenario=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
small=(--set scenario.envs=16 --set scenario.threads=1 --set timing.episode_steps=100 --set shot.fire_time_min_s=0.2
       --set shot.fire_time_max_s=0.4 --set 'train.hidden_sizes=[16, 16]' --set train.minibatch_size=256
       --set train.horizon_steps=32 --set train.checkpoint_every=1 --set train.threads=1)
# A good checkpoint after epoch 1 ...
"$recoil" train "$scenario" --out "$dir/run" --seed 5 "${small[@]}" --set train.epochs=1 2> /dev/null
cp "$dir/run/checkpoint.pt" "$dir/epoch1.pt"
one_epoch=$(stat -c %s "$dir/run/checkpoint.pt")
# ... then, resumed for more epochs, a file-size limit just under a checkpoint's
# size (a checkpoint holds the environments' snapshot: its size does not grow
# with the epochs), so that the epoch-2 checkpoint cannot be written.
limit_kib=$(( (one_epoch - 1) / 1024 ))
status=0
# SIGXFSZ ignored: the write fails with EFBIG, as it fails with ENOSPC on a full disk.
( ulimit -f "$limit_kib"; trap "" XFSZ; exec "$recoil" train "$scenario" --out "$dir/run" --seed 5 --resume "${small[@]}" --set train.epochs=5 ) \
  2> "$dir/err.txt" || status=$?
cat "$dir/err.txt"
test "$status" -eq 1 || { echo "exit $status, expected 1"; exit 1; }
grep -q "^recoil train: error: .*checkpoint.pt: write failed: File too large (the previous checkpoint, if any, is kept)$" "$dir/err.txt"
! grep -q "terminate called" "$dir/err.txt"
! ls "$dir/run" | grep -q partial   # no half-written file left
cmp "$dir/run/checkpoint.pt" "$dir/epoch1.pt"   # the last good checkpoint, untouched
# It is intact: --resume reads it (and, asked for 1 epoch, has nothing to do but write policy.pt).
"$recoil" train "$scenario" --out "$dir/run" --seed 5 --resume "${small[@]}" --set train.epochs=1 2> "$dir/resume.txt"
grep -q 'already holds 1 of 1 epochs' "$dir/resume.txt"
test -s "$dir/run/policy.pt"
echo "checkpoint write failure: ok"
