#!/usr/bin/env bash
# A sweep killed outright (SIGKILL: no handler runs) still leaves its
# trainings resumable: each running training hears of it (SIGHUP, the
# parent-death signal, once per thread of the dying sweep it is handed to),
# finishes its epoch, writes its checkpoint and exits 4; nothing
# half-written is left, and no training keeps running.
set -euo pipefail
recoil=$1 source_dir=$2
dir=$(mktemp -d)
sweep=
cleanup() {
  [ -n "$sweep" ] && kill -KILL "$sweep" 2>/dev/null || true
  for p in $(pgrep -f -- "$dir/out"); do kill -TERM "$p" 2>/dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/out/*/log.txt; do echo "== $f"; tail -5 "$f"; done; exit 1; }

# Three tiny trainings that never end by themselves, run side by side (three worker threads).
cat > "$dir/sweep.toml" <<TOML
[sweep]
name = "killed"
train_scenario = "$source_dir/scenarios/train_it_policy.toml"
eval_scenario = "$source_dir/scenarios/hover_one_shot.toml"
episodes = 1
parallel = 3
train_overrides = ["scenario.envs=16", "timing.episode_steps=100", "shot.fire_time_min_s=0.2",
                   "shot.fire_time_max_s=0.4", "train.hidden_sizes=[16, 16]", "train.minibatch_size=256",
                   "train.horizon_steps=32", "train.threads=1", "train.epochs=100000"]
[[sweep.axis]]
key = "seed"
values = [1, 2, 3]
TOML

"$recoil" sweep "$dir/sweep.toml" --out "$dir/out" > "$dir/sweep.out" 2> "$dir/sweep.err" &
sweep=$!
for seed in 1 2 3; do
  for _ in $(seq 1 600); do
    test "$(grep -c 'recoil train: epoch ' "$dir/out/seed$seed/log.txt" 2>/dev/null || echo 0)" -ge 2 && break
    sleep 0.1
  done
done
kill -KILL "$sweep"
wait "$sweep" 2>/dev/null || true
sweep=
for _ in $(seq 1 600); do pgrep -f -- "$dir/out" > /dev/null || break; sleep 0.1; done
! pgrep -af -- "$dir/out" || fail "a training still runs after the sweep was killed"
for seed in 1 2 3; do
  job=$dir/out/seed$seed
  ! ls "$job/train" | grep -q partial || fail "seed$seed: half-written files: $(ls "$job/train")"
  test -s "$job/train/checkpoint.pt" || fail "seed$seed: no checkpoint"
  grep -q "recoil train: interrupted after epoch" "$job/log.txt" || fail "seed$seed: did not stop cleanly"
  grep -q 'recoil train: SIGHUP (the sweep or population that started this training stops or ended' "$job/log.txt" ||
    fail "seed$seed: no stop announced"
  test ! -e "$job/train/policy.pt" || fail "seed$seed: an interrupted training left a policy.pt"
  logged=$(tail -1 "$job/train/train_log.csv" | cut -d, -f1)
  echo "seed$seed: stopped after epoch $logged with its checkpoint"
done
echo "sweep killed: every training checkpointed"
