#!/usr/bin/env bash
# `recoil report` on a hand-made sweep folder: two policies × two seeds plus
# an unfinished job, a job that never ran and one whose metrics.csv is
# garbage; the table must show mean ± std over the seeds, and every job of
# jobs.csv left out must be named.
set -euo pipefail
recoil=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
job() {  # id index policy seed p_x p_norm crashed recovery_s
  mkdir -p "$dir/$1/eval"
  printf 'id = "%s"\nindex = %s\n[labels]\nscenario = "%s"\nseed = "%s"\n' "$1" "$2" "$3" "$4" > "$dir/$1/job.toml"
  printf 'policy,episodes,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std,recovery_s,recovery_s_std,crashed\n%s,8,%s,0,0.1,0,0.1,0,%s,0,100,0,%s,0,%s\n' \
    "$1" "$5" "$6" "$8" "$7" > "$dir/$1/eval/metrics.csv"
  touch "$dir/$1/DONE"
}
job Nominal_seed1 0 Nominal 1 0.8 0.9 8 inf
job Nominal_seed2 1 Nominal 2 0.6 0.7 3 inf
job IT_seed1 2 IT-Policy 1 0.1 0.2 0 1.5
job IT_seed2 3 IT-Policy 2 0.3 0.4 0 inf
mkdir -p "$dir/IT_seed3" && printf 'id = "IT_seed3"\nindex = 4\n[labels]\nscenario = "IT-Policy"\nseed = "3"\n' > "$dir/IT_seed3/job.toml"
job Nominal_seed3 5 Nominal 3 0.5 0.5 0 1.0
printf 'policy,episodes,p_x\nNominal_seed3,8,0.5,garbage\n' > "$dir/Nominal_seed3/eval/metrics.csv"
# jobs.csv, as `recoil sweep` writes it; IT_seed4 (index 6) never ran (another shard's).
{ echo 'index,id,train_scenario,seed,overrides,train_overrides'
  i=0; for id in Nominal_seed1 Nominal_seed2 IT_seed1 IT_seed2 IT_seed3 Nominal_seed3 IT_seed4; do
    echo "$i,$id,/x/train.toml,1,,train.hidden_sizes=[64, 64]"; i=$((i + 1)); done; } > "$dir/jobs.csv"
"$recoil" report "$dir" > "$dir/out.txt" 2> "$dir/err.txt"
grep -q '^4 of 7 jobs; 2 not finished, 1 unreadable left out' "$dir/out.txt"
grep -q '^recoil report: warning: 4 of 7 jobs; left out: IT_seed3 (not finished), IT_seed4 (not finished), Nominal_seed3 (unreadable: eval/metrics.csv: 3 columns but 4 cells)$' "$dir/err.txt"
grep -q '4 of 7 jobs (INCOMPLETE)' "$dir/report.md"
grep -q 'IT_seed4 (not finished)' "$dir/report.md"
# --require-complete: exit 1, the jobs left out named, and no table written (README, exit codes).
status=0; "$recoil" report "$dir" --require-complete --out "$dir/strict" > "$dir/strict.txt" 2> "$dir/err.txt" || status=$?
test "$status" -eq 1
grep -q '^recoil report: warning: 4 of 7 jobs; left out: IT_seed3 (not finished)' "$dir/err.txt"
grep -q '^recoil report: error: .*: incomplete: 4 of 7 jobs finished and readable (--require-complete: no report written)$' "$dir/err.txt"
test ! -e "$dir/strict"  # no report.md, summary.csv or p_norm.png, not even the folder
test ! -s "$dir/strict.txt"
# Nominal: p_x mean 0.7, sample std 0.1414; IT: p_x 0.2 ± 0.1414, p_norm 0.3 ± 0.1414
grep -q '| Nominal | 2 | 0.700 ± 0.141 |.* | 11 of 16 |$' "$dir/report.md"  # crashed episodes summed over seeds
grep -q '| IT-Policy | 2 | 0.200 ± 0.141 |' "$dir/report.md"
grep -q 'IT_seed3' "$dir/report.md"  # the unfinished job is named, not counted
grep -q '^scenario,seeds,p_x,p_x_std' "$dir/summary.csv"
grep -q '^Nominal,2,0.7,0.141421' "$dir/summary.csv"
# recovery_s over the seeds that settled at all: IT 1.5 from one seed, Nominal none (inf, 0)
column() { awk -F, -v want="$2" -v row="$3" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == want) c = i } $1 == row { print $c }' "$1"; }
test "$(column "$dir/summary.csv" recovery_s IT-Policy)" = 1.5
test "$(column "$dir/summary.csv" recovery_s_std IT-Policy)" = 0
test "$(column "$dir/summary.csv" recovery_s Nominal)" = inf
test "$(column "$dir/summary.csv" recovery_s_std Nominal)" = 0
png_ok() { test "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a && test "$(stat -c %s "$1")" -gt 5000; }
png_ok "$dir/p_norm.png"  # ‖p‖ per policy, error bars over seeds
grep -q '(p_norm.png)' "$dir/report.md"

# Two axes (H × T_t, as Table III): the report adds a grid of ‖p‖ / Σ_u.
grid=$dir/grid
cell() {  # id index H Tt seed p_norm effort
  mkdir -p "$grid/$1/eval"
  printf 'id = "%s"\nindex = %s\n[labels]\nH = "%s"\nTt = "%s"\nseed = "%s"\n' "$1" "$2" "$3" "$4" "$5" > "$grid/$1/job.toml"
  printf 'policy,episodes,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std\n%s,8,0.1,0,0.1,0,0.1,0,%s,0,%s,0\n' \
    "$1" "$6" "$7" > "$grid/$1/eval/metrics.csv"
  touch "$grid/$1/DONE"
}
cell H0_Tt0.1_seed1 0 H0 Tt0.1 1 0.30 200
cell H0_Tt0.1_seed2 1 H0 Tt0.1 2 0.40 240
cell H0_Tt0.5_seed1 2 H0 Tt0.5 1 0.20 150
cell H10_Tt0.1_seed1 3 H10 Tt0.1 1 0.25 300
printf 'index,id,train_scenario,seed,overrides,train_overrides\n0,H0_Tt0.1_seed1,,1,,\n1,H0_Tt0.1_seed2,,2,,\n2,H0_Tt0.5_seed1,,1,,\n3,H10_Tt0.1_seed1,,1,,\n' > "$grid/jobs.csv"
"$recoil" report "$grid" --require-complete > /dev/null  # every job finished: exit 0
grep -q '^| H \\ Tt | Tt0.1 | Tt0.5 |$' "$grid/report.md"
grep -q '^| H0 | 0.350 / 220 | 0.200 / 150 |$' "$grid/report.md"
grep -q '^| H10 | 0.250 / 300 | – |$' "$grid/report.md"  # a cell without finished jobs
png_ok "$grid/p_norm.png"  # a line per H against T_t
grep -qF "set xtics ('Tt0.1' 0, 'Tt0.5' 1)" "$grid/plot_data/p_norm.gp"
grep -o "title '[^']*'" "$grid/plot_data/p_norm.gp" | grep -q "title 'H10'"
# Named after sweep.name (sweep.toml), with the training overrides every job
# shares, and recovery and peak in the table; --out puts the report elsewhere.
printf '# Written by recoil sweep\nname = "fixture sweep"\nfile = "x.toml"\ntrain_overrides = ["train.epochs=50"]\n' > "$dir/sweep.toml"
"$recoil" report "$dir" --out "$dir/elsewhere" > /dev/null 2>&1
grep -q '^# Sweep fixture sweep$' "$dir/elsewhere/report.md"
grep -q 'Every job.s training also sets: `train.epochs=50`' "$dir/elsewhere/report.md"
grep -q '| seeds | p_x (m) | p_y (m) | p_z (m) | ‖p‖ (m) | Σ_u | peak (m) | recovery (s) | pitch at shot (deg) | lost episodes |' "$dir/elsewhere/report.md"
# IT: recovery over the seed that settled, 1.50 ± 0.00; peak not in these metrics: –
grep -q '| IT-Policy | 2 | 0.200 ± 0.141 |.* | – | 1.50 ± 0.00 |' "$dir/elsewhere/report.md"
test -s "$dir/elsewhere/summary.csv"
grep -q "^## summary.csv$" "$dir/elsewhere/columns.md"
test "$(stat -c %Y "$dir/report.md")" -le "$(stat -c %Y "$dir/elsewhere/report.md")"
echo "report: ok"
