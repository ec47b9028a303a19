#!/usr/bin/env bash
# A running sweep stops cleanly: SIGINT or SIGTERM stops the sweep and the
# training it runs (no orphan keeps training), the interrupted job is left
# resumable (not FAILED, not DONE, no policy.pt), the sweep exits 4 without
# starting the next job, a second sweep on a job another one is running
# refuses it, and a rerun resumes the job and finishes it.
set -euo pipefail
recoil=$1 source_dir=$2
dir=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$dir"/out/*/log.txt; do echo "== $f"; tail -5 "$f"; done; exit 1; }

# A tiny training that never ends by itself (100000 epochs), two seeds.
sweep_file() {  # name epochs
  cat > "$dir/$1.toml" <<TOML
[sweep]
name = "stop"
train_scenario = "$source_dir/scenarios/train_it_policy.toml"
eval_scenario = "$source_dir/scenarios/hover_one_shot.toml"
episodes = 1
parallel = 1
train_overrides = ["scenario.envs=16", "timing.episode_steps=100", "shot.fire_time_min_s=0.2",
                   "shot.fire_time_max_s=0.4", "train.hidden_sizes=[16, 16]", "train.minibatch_size=256",
                   "train.horizon_steps=32", "train.checkpoint_every=1000", "train.threads=1", "train.epochs=$2"]
[[sweep.axis]]
key = "seed"
values = [1, 2]
TOML
}
sweep_file endless 100000
job=$dir/out/seed1

wait_for_epochs() {  # log count: this run has trained `count` epochs (a resumed run starts past 1)
  for _ in $(seq 1 600); do
    test "$(cat "$1" 2>/dev/null | grep -c 'recoil train: epoch ')" -ge "$2" && return 0
    sleep 0.1
  done
  fail "fewer than $2 epochs in $1"
}
no_training_left() {  # nothing of ours may still run
  sleep 0.2
  if pgrep -f -- "$dir/out" > /dev/null; then pgrep -af -- "$dir/out"; fail "a process still runs on $dir/out"; fi
}
expect_interrupted() {  # status stderr
  test "$1" -eq 4 || fail "sweep exit $1 after the signal, expected 4 (interrupted)"
  grep -q 'interrupted (resumable)' "$2" || fail "job not reported as interrupted: $(cat "$2")"
  ! grep -q FAILED "$2" || fail "interrupted job reported as FAILED"
  test ! -e "$job/DONE" || fail "interrupted job marked DONE"
  test -s "$job/train/checkpoint.pt" || fail "no checkpoint"
  test ! -e "$job/train/policy.pt" || fail "interrupted training left a policy.pt"
  test ! -e "$dir/out/seed2/train" || fail "the sweep went on with the next job"
}

for signal in INT TERM; do
  rm -f "$job/log.txt"  # wait for this run's epochs, not the last run's
  "$recoil" sweep "$dir/endless.toml" --out "$dir/out" > "$dir/sweep.out" 2> "$dir/sweep.err" &
  pid=$!; pids+=("$pid")
  wait_for_epochs "$job/log.txt" 3
  kill -"$signal" "$pid"
  status=0; wait "$pid" || status=$?
  expect_interrupted "$status" "$dir/sweep.err"
  no_training_left
  echo "SIG$signal: sweep exit 4, job resumable, no orphan"
done

# A SIGTERM that reaches every process (scancel, a cgroup kill): the sweep
# gets one and passes a stop on, then the training gets its own. The training
# must still checkpoint: had the sweep passed on a SIGTERM, the training's own
# would be its second and end it at once. Epochs of 32 768 samples leave time
# for both signals inside one epoch.
sed 's/"scenario.envs=16"/"scenario.envs=256"/; s/"train.horizon_steps=32"/"train.horizon_steps=128"/' \
  "$dir/endless.toml" > "$dir/slow.toml"
slow_job=$dir/slow_out/seed1
"$recoil" sweep "$dir/slow.toml" --out "$dir/slow_out" > "$dir/slow.out" 2> "$dir/slow.err" &
pid=$!; pids+=("$pid")
wait_for_epochs "$slow_job/log.txt" 2
training=$(pgrep -f -- "--out $slow_job/train( |$)" | head -1)
test -n "$training" || fail "no training runs for seed1"
kill -TERM "$pid"
for _ in $(seq 1 200); do grep -q 'stopping after this epoch' "$slow_job/log.txt" && break; sleep 0.01; done
grep -q 'stopping after this epoch' "$slow_job/log.txt" || fail "the training was not told to stop"
kill -TERM "$training" || fail "the training ended before its own SIGTERM: the test's epochs are too short"
status=0; wait "$pid" || status=$?
test "$status" -eq 4 || fail "sweep exit $status after SIGTERM to all, expected 4: $(cat "$dir/slow.err")"
grep -q 'recoil train: interrupted after epoch' "$slow_job/log.txt" || fail "the training did not stop cleanly: $(tail -3 "$slow_job/log.txt")"
test -s "$slow_job/train/checkpoint.pt" || fail "the training left no checkpoint"
test ! -e "$dir/slow_out/seed2/train" || fail "the sweep went on with the next job"
no_training_left
echo "SIGTERM to the sweep and the training: sweep exit 4, the training checkpointed"

# A second sweep on a job that one is running refuses it.
rm -f "$job/log.txt"
"$recoil" sweep "$dir/endless.toml" --out "$dir/out" > "$dir/a.out" 2> "$dir/a.err" &
first=$!; pids+=("$first")
wait_for_epochs "$job/log.txt" 3
status=0; "$recoil" sweep "$dir/endless.toml" --out "$dir/out" --shard 0/2 > "$dir/b.out" 2> "$dir/b.err" || status=$?
test "$status" -eq 1 || fail "second sweep on a locked job: exit $status, expected 1"
grep -q "seed1 skipped .*: its folder is locked by another process (pid $first)" "$dir/b.err" || fail "$(cat "$dir/b.err")"
grep -q "recoil sweep: error: 1 jobs are being run by another process" "$dir/b.err" || fail "$(cat "$dir/b.err")"
kill -TERM "$first"
status=0; wait "$first" || status=$?
test "$status" -eq 4 || fail "first sweep exit $status"
no_training_left
echo "lock: a second sweep refuses the running job"

# The rerun (of seed1's share) resumes the interrupted job and finishes it.
stopped_at=$(tail -1 "$job/train/train_log.csv" | cut -d, -f1)
sweep_file finite $((stopped_at + 2))
"$recoil" sweep "$dir/finite.toml" --out "$dir/out" --shard 0/2 > "$dir/c.out" 2> "$dir/c.err" || fail "rerun: $(cat "$dir/c.err")"
grep -q -- "train .* --resume" "$job/log.txt" || fail "the rerun did not resume seed1"
test -e "$job/DONE" && test -s "$job/eval/metrics.csv" || fail "the rerun did not finish seed1"
test "$(tail -1 "$job/train/train_log.csv" | cut -d, -f1)" -eq $((stopped_at + 2)) || fail "seed1 did not resume"
test "$(head -2 "$job/train/train_log.csv" | tail -1 | cut -d, -f1)" -eq 1 || fail "seed1's log lost its first epochs"
echo "rerun: resumed at epoch $stopped_at, done"
echo "sweep stop and resume: ok"
