#!/usr/bin/env bash
# Hostile files and folders on the command line: each is one line naming the
# file, exit 1, before any work, and nothing written.
#   files_and_folders.sh RECOIL SOURCE_DIR WITH_TORCH
set -euo pipefail
recoil=$1 source=$2 with_torch=$3
scenario=$source/scenarios/hover_one_shot.toml
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
small=(--set scenario.envs=2 --set scenario.threads=1 --set timing.episode_steps=50)
# expect NAME STATUS REGEX COMMAND...: the command exits STATUS, its stderr matches REGEX (grep -E),
# is one line, and it took less than 20 s (a read without bound took minutes).
expect() {
  local name=$1 want=$2 regex=$3; shift 3
  local status=0 start=$SECONDS
  timeout 60 "$@" > "$dir/$name.out" 2> "$dir/$name.err" || status=$?
  if [ "$status" -ne "$want" ] || ! grep -q -E "$regex" "$dir/$name.err" || [ $((SECONDS - start)) -ge 20 ]; then
    echo "$name: exit $status after $((SECONDS - start)) s (expected $want, stderr matching: $regex):"; cat "$dir/$name.err"; exit 1
  fi
  grep -v 'warning' "$dir/$name.err" | { [ "$(wc -l)" -le 1 ] || { echo "$name: more than one line:"; cat "$dir/$name.err"; exit 1; }; }
}

# Unbounded reads: /dev/zero as a tabulated curve, a pipe as a curve.
expect curve_zero 1 '^recoil rollout: error: .*/dev/zero: is a device, pipe or socket, not a force curve file \(a regular file\)' \
  "$recoil" rollout "$scenario" --out "$dir/r1" "${small[@]}" \
  --set disturbance.config.profile=tabulated --set disturbance.config.curve_file=/dev/zero
mkfifo "$dir/curve.csv"
expect curve_pipe 1 "$dir/curve.csv: is a device, pipe or socket, not a force curve file" \
  "$recoil" rollout "$scenario" --out "$dir/r2" "${small[@]}" \
  --set disturbance.config.profile=tabulated --set "disturbance.config.curve_file=$dir/curve.csv"
test ! -e "$dir/r1" && test ! -e "$dir/r2"

# A scenario name of 200 000 characters: refused, and not echoed.
{ printf '[scenario]\nname = "'; head -c 200000 /dev/zero | tr '\0' x; printf '"\n'; } > "$dir/long.toml"
expect long_name 1 "$dir/long.toml:2: scenario.name: 200000 bytes long; at most 256" \
  "$recoil" rollout "$dir/long.toml" --out "$dir/r0"
test "$(wc -c < "$dir/long_name.err")" -lt 1000

# replay of a regular file is not "no such folder".
echo x > "$dir/a_file"
expect replay_file 1 "^recoil replay: error: $dir/a_file: is a file, not a run folder" "$recoil" replay "$dir/a_file"

# --out on a regular file: one line, and for eval before the evaluation runs (no progress line).
expect rollout_out_file 1 "^recoil rollout: error: $dir/a_file: exists and is not a folder" \
  "$recoil" rollout "$scenario" --out "$dir/a_file" "${small[@]}"
expect eval_out_file 1 "^recoil eval: error: $dir/a_file: exists and is not a folder" \
  "$recoil" eval "$scenario" --policy a=plugin:position_hold --episodes 2 --no-plots --out "$dir/a_file" "${small[@]}"
! grep -q 'episodes,' "$dir/eval_out_file.err"
# --out that cannot be created is not a lack of disk space.
expect rollout_proc 1 '^recoil rollout: error: /proc/forbidden: cannot create the folder: /proc takes no new folders$' \
  "$recoil" rollout "$scenario" --out /proc/forbidden "${small[@]}"
! grep -q 'free' "$dir/rollout_proc.err"
expect eval_under_file 1 "^recoil eval: error: $dir/a_file/run: cannot create the folder: $dir/a_file is a file$" \
  "$recoil" eval "$scenario" --policy a=plugin:position_hold --episodes 2 --no-plots --out "$dir/a_file/run" "${small[@]}"

# The recording past a file-size limit (as on a full disk): the file and the reason.
"$recoil" rollout "$scenario" --out "$dir/run" "${small[@]}" > /dev/null 2>&1
mkdir -p "$dir/page"
status=0
( ulimit -f 64; trap "" XFSZ; exec "$recoil" replay "$dir/run" --mcap --out "$dir/page/replay.html" ) \
  > /dev/null 2> "$dir/mcap.err" || status=$?
test "$status" -eq 1 || { echo "mcap: exit $status"; cat "$dir/mcap.err"; exit 1; }
grep -q -E "^recoil replay: error: $dir/page/episodes.mcap: mcap: write failed: File too large$" "$dir/mcap.err" ||
  { echo "mcap:"; cat "$dir/mcap.err"; exit 1; }
test -z "$(ls "$dir/page")"  # nothing half-written

# An invalid --shard writes nothing (no jobs.csv, provenance.toml or sweep.toml).
expect bad_shard 1 '^recoil sweep: error: --shard 5/2: expected I/N' \
  "$recoil" sweep "$source/scenarios/sweeps/table2.toml" --out "$dir/sweep" --shard 5/2 --dry-run
test ! -e "$dir/sweep"
expect sweep_out_file 1 "^recoil sweep: error: $dir/a_file: exists and is not a folder" \
  "$recoil" sweep "$source/scenarios/sweeps/table2.toml" --out "$dir/a_file" --dry-run

if [ "$with_torch" = 1 ]; then
  # A policy file that is /dev/zero (it was read for two minutes, then std::bad_alloc), or a folder.
  expect policy_zero 1 '/dev/zero: is a device, pipe or socket, not a policy file \(a regular file\)' \
    "$recoil" rollout "$scenario" --out "$dir/r3" "${small[@]}" --set policy.plugin=mlp --set policy.config.file=/dev/zero
  mkdir "$dir/policy_folder.pt"
  expect policy_folder 1 "$dir/policy_folder.pt: is a folder, not a policy file" \
    "$recoil" rollout "$scenario" --out "$dir/r4" "${small[@]}" --set policy.plugin=mlp \
    --set "policy.config.file=$dir/policy_folder.pt"
  expect eval_policy_folder 1 "^recoil eval: error: --policy a=$dir/policy_folder.pt: $dir/policy_folder.pt: is a folder, not a policy file$" \
    "$recoil" eval "$scenario" --policy "a=$dir/policy_folder.pt" --episodes 2 --no-plots --out "$dir/r5" "${small[@]}"
  ! grep -q basic_filebuf "$dir/policy_folder.err" "$dir/eval_policy_folder.err"
  expect train_out_file 1 "^recoil train: error: $dir/a_file: exists and is not a folder" \
    "$recoil" train "$source/scenarios/train_it_policy.toml" --out "$dir/a_file" --set train.epochs=1
fi
echo "files and folders: ok"
