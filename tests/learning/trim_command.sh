#!/usr/bin/env bash
# `recoil trim` end to end: the trimmed shipped IT-Policy commands hover at
# the hover state (a second trim finds nothing left to trim) and keeps its
# action meaning; bad input is one line "recoil trim: error: ...", exit 1,
# nothing written.
set -euo pipefail
recoil=$1 source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
policy="$source_dir/scenarios/policies/it_policy.pt"

"$recoil" trim "$policy" --out "$work/trimmed.pt" >"$work/first.txt"
cat "$work/first.txt"
grep -q -- "-0.012912 -0.061411 0.012800 -> " "$work/first.txt"   # it_policy.pt's mean action at hover
"$recoil" trim "$work/trimmed.pt" --out "$work/twice.pt" >"$work/second.txt"
cat "$work/second.txt"
awk '/mean action at hover/ { for (i = NF - 6; i <= NF - 4; ++i) if ($i + 0 > 1e-6 || $i + 0 < -1e-6) exit 1 }' "$work/second.txt"
"$recoil" export "$work/trimmed.pt" --out "$work/export" --format c >/dev/null
grep -q '^#define RECOIL_POLICY_MAX_BODY_RATE_RAD_S 3.0$' "$work/export/recoil_policy.h"
grep -q 'trimmed at hover by' "$work/export/recoil_policy.h"

expect_error() {  # NAME ARGS...
  local name=$1
  shift
  local status=0
  "$recoil" trim "$@" 2>"$work/$name.err" >/dev/null || status=$?
  echo "$name: exit $status: $(cat "$work/$name.err")"
  test "$status" -eq 1
  test "$(wc -l <"$work/$name.err")" -eq 1
  grep -q '^recoil trim: error: ' "$work/$name.err"
}
expect_error missing "$work/no_such.pt" --out "$work/o1.pt"
test ! -e "$work/o1.pt"
echo "not a policy" >"$work/text.pt"
expect_error not_a_policy "$work/text.pt" --out "$work/o2.pt"
test ! -e "$work/o2.pt"
cp "$policy" "$work/same.pt"
expect_error onto_itself "$work/same.pt" --out "$work/same.pt"
cmp "$policy" "$work/same.pt"
expect_error into_proc "$policy" --out /proc/recoil_trim_test.pt
echo "trim command: ok"
