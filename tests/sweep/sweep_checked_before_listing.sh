#!/usr/bin/env bash
# `recoil sweep` checks every job's scenarios before it lists (--dry-run),
# emits (--emit-slurm) or runs anything: a job that would fail at run time is
# an error naming the job, with nothing written. Two jobs of one name and
# `--shard ''` are refused; `recoil validate` says the same.
#   sweep_checked_before_listing.sh RECOIL SOURCE_DIR torch|notorch
set -euo pipefail
recoil=$1 source_dir=$2 torch=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
scenario="$source_dir/scenarios/hover_one_shot.toml"
train="$source_dir/scenarios/train_nominal.toml"

# sweep_file NAME AXIS_KEY AXIS_VALUES [TRAIN_SCENARIO] [TRAIN_OVERRIDES]
sweep_file() {
  cat >"$out/$1.toml" <<TOML
[sweep]
name = "$1"
train_scenario = "${4:-$train}"
eval_scenario = "$scenario"
train_overrides = [${5:-}]
[[sweep.axis]]
key = "$2"
values = $3
TOML
  echo "$out/$1.toml"
}

# refused WHAT ARGS...: exit 1, "recoil sweep: error: ...WHAT...", and no file in the sweep folder.
refused() {
  local what=$1
  shift
  if "$recoil" sweep "$@" --out "$out/dir" >"$out/stdout" 2>"$out/stderr"; then
    echo "expected a refusal: recoil sweep $*"; cat "$out/stdout"; exit 1
  fi
  grep -q "^recoil sweep: error: .*$what" "$out/stderr" || { echo "expected '$what' in:"; cat "$out/stderr"; exit 1; }
  test -z "$(cat "$out/stdout")" || { echo "listed before refusing:"; cat "$out/stdout"; exit 1; }
  test ! -e "$out/dir" || { echo "wrote before refusing:"; ls -R "$out/dir"; exit 1; }
}

f=$(sweep_file misspelt shot.lead_tme_s "[0.4, 0.5]")
refused "shot.lead_tme_s: unknown key (did you mean 'lead_time_s'?) (job shot.lead_tme_s=0.4 of $f)" "$f" --dry-run
refused "shot.lead_tme_s: unknown key" "$f" --emit-slurm
f=$(sweep_file negative shot.lead_time_s "[0.5, -3]")
refused "shot.lead_time_s: must be > 0, got -3 (job shot.lead_time_s=-3 of" "$f" --dry-run
f=$(sweep_file missing seed "[1, 2]" "$out/no_such_train.toml")
refused "$out/no_such_train.toml" "$f" --dry-run
if [ "$torch" = torch ]; then
  f=$(sweep_file epochz seed "[1, 2]" "$train" '"train.epochz=3"')
  refused "train.epochz: unknown key" "$f" --dry-run
  refused "train.epochz: unknown key" "$f" --emit-slurm
fi
f=$(sweep_file twice seed "[1, 1]")
refused "jobs 0 and 1 are both named 'seed1'" "$f" --dry-run
if "$recoil" validate "$f" >"$out/stdout" 2>"$out/stderr"; then echo "validate took two jobs named seed1"; exit 1; fi
grep -q "both named 'seed1'" "$out/stderr"

f=$(sweep_file good seed "[1, 2]")
refused "--shard '': expected I/N" "$f" --dry-run --shard ''
"$recoil" sweep "$f" --dry-run --out "$out/dir" >"$out/stdout"
grep -q "sweep good: 2 jobs" "$out/stdout"
test "$(grep -c "'train'" "$out/stdout")" -eq 2
echo "sweep_checked_before_listing: ok"
