#!/usr/bin/env bash
# Bad input for the replay: one clear error line and no page, or a page that
# says what it left out; never a partial file, never a page past its budget.
# And the installed `recoil` finds the page's files in its prefix.
#   replay_bad_input.sh RECOIL SCENARIO BUILD_DIR
set -euo pipefail
recoil=$1 scenario=$2 build_dir=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Runs `recoil ARGS` expecting exit 1 and one "recoil replay: error: <what>" line on stderr.
fails_with() {
  local what=$1
  shift
  if "$recoil" "$@" >"$out/stdout" 2>"$out/stderr"; then
    echo "expected a failure: recoil $*"
    exit 1
  fi
  test "$(wc -l <"$out/stderr")" -eq 1 || { cat "$out/stderr"; exit 1; }
  grep -q "^recoil $1: error: .*$what" "$out/stderr" || { echo "expected '$what' in:"; cat "$out/stderr"; exit 1; }
}
no_page_in() {
  test ! -e "$1/replay.html"
  test -z "$(find "$1" -name '*.partial.*')"
}

fails_with "no such folder" replay "$out/nowhere"
mkdir "$out/no_csv"
fails_with "no timeseries.csv" replay "$out/no_csv"
no_page_in "$out/no_csv"
mkdir "$out/empty_file"
: >"$out/empty_file/timeseries.csv"
fails_with "empty file" replay "$out/empty_file"
no_page_in "$out/empty_file"
mkdir "$out/empty_run"
echo "policy,env,episode,step,t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,u_thrust,u_wx,u_wy,trigger,fd_x,fd_y,fd_z,rotor_1,rotor_2,rotor_3,rotor_4" \
  >"$out/empty_run/timeseries.csv"
fails_with "no rows" replay "$out/empty_run"
no_page_in "$out/empty_run"
mkdir "$out/not_ours"
printf 'a,b\n1,2\n' >"$out/not_ours/timeseries.csv"
fails_with "the header is not timeseries.csv's" replay "$out/not_ours"
mkdir "$out/cut"
{ cat "$out/empty_run/timeseries.csv"; echo "p,0,0,0,0,1,2"; } >"$out/cut/timeseries.csv"
fails_with "timeseries.csv:2: 7 columns, expected 29" replay "$out/cut"
no_page_in "$out/cut"

# More episodes than a page holds (1100 × 50 steps > 50 000 samples): the page keeps the first that fit and says so; the CSV keeps them all.
"$recoil" eval "$scenario" --set timing.episode_steps=50 --policy hold=plugin:position_hold --episodes 1100 \
  --out "$out/many" --no-plots --mcap 2>"$out/stderr" >/dev/null
test "$(awk -F, 'NR > 1 {print $2}' "$out/many/timeseries.csv" | sort -u | wc -l)" -eq 1100
test ! -e "$out/many/replay.html"
"$recoil" replay "$out/many" 2>"$out/stderr" >/dev/null
grep -q "^recoil replay: note: shows the first 1000 of 1100 episodes of each policy" "$out/stderr"
size=$(stat -c %s "$out/many/replay.html")
echo "1100 episodes of 50 steps: replay.html of $size bytes"
test "$size" -lt 5000000
grep -q '"episodes_in_run":1100,"note":"shows the first 1000 of 1100 episodes' "$out/many/replay.html"
test "$(grep -o '"episode [0-9]*"' "$out/many/replay.html" | wc -l)" -eq 1000
# The same from eval itself, and the recording keeps the same episodes.
"$recoil" eval "$scenario" --set timing.episode_steps=50 --policy hold=plugin:position_hold --episodes 1100 \
  --out "$out/many2" --mcap 2>"$out/stderr" >/dev/null
grep -q "^recoil eval: note: shows the first 1000 of 1100 episodes" "$out/stderr"
test "$(stat -c %s "$out/many2/replay.html")" -lt 5000000
grep -q "shows the first 1000 of 1100" "$out/many2/report.md"

# One episode longer than a page holds: no page, a note, the run itself succeeds.
"$recoil" eval "$scenario" --set timing.episode_steps=60000 --policy hold=plugin:position_hold --episodes 1 \
  --out "$out/long" 2>"$out/stderr" >/dev/null
grep -q "^recoil eval: note: no replay.html or episodes.mcap: one episode of every policy holds 60000 samples" "$out/stderr"
no_page_in "$out/long"
test -s "$out/long/metrics.csv"

# A `recoil` whose prefix has no page files fails before any work, and leaves nothing.
mkdir -p "$out/bare/bin"
cp "$recoil" "$out/bare/bin/recoil"
recoil_real=$recoil
recoil="$out/bare/bin/recoil"
fails_with "the replay page's files are missing: no $out/bare/share/recoil/replay/replay.html" replay "$out/many"
mkdir "$out/bare_eval"
fails_with "the replay page's files are missing" eval "$scenario" --policy hold=plugin:position_hold --episodes 1 --out "$out/bare_eval"
test -z "$(ls -A "$out/bare_eval")"
recoil=$recoil_real

# The installed `recoil` finds the installed page files.
cmake --install "$build_dir" --prefix "$out/prefix" >/dev/null
"$out/prefix/bin/recoil" replay "$out/many" --out "$out/installed.html" >/dev/null 2>&1
cmp <(head -c 3000 "$out/installed.html") <(head -c 3000 "$out/many/replay.html")
echo "replay bad input: ok"
