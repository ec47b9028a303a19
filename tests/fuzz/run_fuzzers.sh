#!/usr/bin/env bash
# Runs a fuzz target of a RECOIL_FUZZ=ON build: first every kept crashing
# input of tests/fuzz/regressions/<target>/ (each must now pass), then
# libFuzzer for SECONDS from a seed corpus made of the shipped scenarios and
# policies, the test fixtures, and a checkpoint of a tiny training.
#   tests/fuzz/run_fuzzers.sh FUZZ_BUILD SECONDS SOURCE_DIR RECOIL_BINARY TARGET
# TARGET: scenario_reader | curve_file_reader | sweep_reader | policy_file_readers. A finding is kept in
# FUZZ_BUILD/findings/<target>/; fix it, then add it to the regressions.
set -euo pipefail
build=$1 seconds=$2 source=$3 recoil=$4 target=$5
fuzzer=$build/bin/${target}_fuzz
test -x "$fuzzer" || { echo "no $fuzzer: build the fuzz targets (the main build does, in build/fuzz)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export LSAN_OPTIONS=suppressions=$source/tests/fuzz/lsan.supp
export TMPDIR=$work  # the policy target's scratch files
corpus=$work/corpus
mkdir -p "$corpus"

case $target in
  scenario_reader)
    # A scenario, then --set assignments after NUL bytes.
    for f in "$source"/scenarios/*.toml "$source"/scenarios/sweeps/*.toml "$source"/tests/fixtures/scenarios/*.toml; do
      cp "$f" "$corpus/$(basename "$f")"
    done
    for f in "$source"/scenarios/paper.toml "$source"/scenarios/train_it_policy.toml; do
      { cat "$f"; printf '\0scenario.envs=2\0disturbance.config.duration_s=0.02\0shot.enabled=false\0'
        printf 'observation.history_steps=3\0policy.config.file="x.pt"\0airframe.inertia_kg_m2=[0.1, 0.1, 0.2]'; } \
        > "$corpus/$(basename "$f" .toml).with_set"
    done
    ;;
  curve_file_reader)
    # The shipped curve, and small ones with comments, CRLF, a rebound and exponents.
    cp "$source"/scenarios/curves/*.csv "$corpus/"
    printf '# a triangle\ntime_s,force_n\n0,0\n0.004,-500\n0.01,0\n' > "$corpus/triangle.csv"
    printf 'time_s,force_n\r\n0,-7\r\n1e-2,-7\r\n' > "$corpus/flat_crlf.csv"
    printf 'time_s,force_n\n0,0\n2e-3,-1.5e3\n5e-3,2.5e2\n9e-3,0\n' > "$corpus/rebound.csv"
    ;;
  sweep_reader)
    # The shipped sweeps, each also with a --shard after a NUL byte.
    for f in "$source"/scenarios/sweeps/*.toml; do
      cp "$f" "$corpus/$(basename "$f")"
      { cat "$f"; printf '\0'; printf '1/3'; } > "$corpus/$(basename "$f" .toml).with_shard"
    done
    ;;
  policy_file_readers)
    # First byte: 0 policy file, 1 checkpoint, 2 the fields of a policy file.
    "$recoil" train "$source/scenarios/train_it_policy.toml" --out "$work/train" --seed 1 --set scenario.envs=4 \
      --set scenario.threads=1 --set timing.episode_steps=50 --set shot.fire_time_min_s=0.1 --set shot.fire_time_max_s=0.2 \
      --set 'train.hidden_sizes=[16, 16]' --set train.horizon_steps=8 --set train.minibatch_size=32 --set train.epochs=1 \
      --set train.threads=1 > /dev/null 2>&1
    for f in "$source"/scenarios/policies/*.pt "$work/train/policy.pt"; do
      { printf '\0'; cat "$f"; } > "$corpus/policy_$(basename "$(dirname "$f")")_$(basename "$f")"
    done
    { printf '\1'; cat "$work/train/checkpoint.pt"; } > "$corpus/checkpoint"
    { printf '\2'; head -c 160 /dev/zero | tr '\0' '\1'; } > "$corpus/fields_ones"
    { printf '\2'; printf '\7%.0s' $(seq 1 160); } > "$corpus/fields_sevens"
    ;;
  *) echo "unknown target $target"; exit 1 ;;
esac


# libtorch 1.13's unpickler trusts a pickle's sizes: a 7 kB corrupt policy.pt
# made it fill a 4 GB string, for a minute under ASan, before it gave up
# (tests/fuzz/known_libtorch/). recoil's archive check now refuses those
# files first; the policy target's memory and time limits stay above that
# for what the check does not cover.
memory_mb=2048 unit_timeout_s=20
[ "$target" = policy_file_readers ] && memory_mb=6144 unit_timeout_s=150
export ASAN_OPTIONS=allocator_may_return_null=1  # an impossible size is bad_alloc, as in a release build

regressions=("$source/tests/fuzz/regressions/$target"/*)
if [ -e "${regressions[0]}" ]; then
  "$fuzzer" -rss_limit_mb=$memory_mb -malloc_limit_mb=$memory_mb "${regressions[@]}" > "$work/regressions.log" 2>&1 || { cat "$work/regressions.log"; echo "$target: a kept crashing input fails again"; exit 1; }
  echo "$target: ${#regressions[@]} kept crashing inputs pass"
fi

findings=$build/findings/$target
mkdir -p "$findings"
status=0
"$fuzzer" -seed="${RECOIL_FUZZ_SEED:-1}" -max_total_time="$seconds" -rss_limit_mb=$memory_mb -malloc_limit_mb=$memory_mb -timeout=$unit_timeout_s -print_final_stats=1 \
  -artifact_prefix="$findings/" "$corpus" > "$work/fuzz.log" 2>&1 || status=$?
grep -E '^stat::number_of_executed_units|^Done' "$work/fuzz.log" || true
if [ "$status" -ne 0 ]; then
  grep -E -A40 'ERROR|runtime error|deadly signal|uncaught' "$work/fuzz.log" | head -80
  echo "$target: finding kept in $findings/ (fix it, then move it to tests/fuzz/regressions/$target/)"
  exit 1
fi
echo "$target: no finding in $seconds s"
