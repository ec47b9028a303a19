#!/usr/bin/env bash
# The exported C, built as a policy plugin from the installed SDK with the
# exported CMakeLists.txt, flown by `recoil eval` under the paper's protocol
# (scenarios/paper.toml, 8 episodes) beside the .pt it came from (the mlp
# plugin, libtorch): for each shipped policy the trajectories agree to 1e-6 m
# at every step of every episode (timeseries.csv holds every digit), so the
# RMSE metrics do too, and the metrics tables agree as printed.
set -euo pipefail
build_dir=$1 source_dir=$2 recoil=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
policies=()
for name in nominal i_policy it_policy; do
  "$recoil" export "$source_dir/scenarios/policies/$name.pt" --out "$work/$name" --format c >/dev/null
  cmake -S "$work/$name" -B "$work/$name/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
  cmake --build "$work/$name/build" -j2 >/dev/null
  policies+=(--policy "pt_$name=$source_dir/scenarios/policies/$name.pt" --policy "c_$name=$work/$name/build/policy_$name.so")
done
"$recoil" eval "$source_dir/scenarios/paper.toml" "${policies[@]}" --episodes 8 --no-plots --out "$work/eval" >/dev/null

for name in nominal i_policy it_policy; do
  # timeseries.csv: policy,env,episode,step,t,px,py,pz,vx,...,u_thrust,u_wx,u_wy,...
  awk -F, -v a="pt_$name" -v b="c_$name" '
    NR == 1 { for (i = 1; i <= NF; ++i) column[$i] = i; next }
    $1 == a { key = $2 "," $3 "," $4; for (i = 5; i <= NF; ++i) ref[key, i] = $i; ++rows_a }
    $1 == b { key = $2 "," $3 "," $4; ++rows_b
              for (i = 5; i <= NF; ++i) { if (!((key, i) in ref)) { missing = 1; continue }
                d = $i - ref[key, i]; if (d < 0) d = -d
                if (i >= column["px"] && i <= column["pz"] && d > max_p) max_p = d
                if (i >= column["u_thrust"] && i <= column["u_wy"] && d > max_u) max_u = d } }
    END { printf "%s: %d steps, max |Δe_p| %.3g m, max |Δu| %.3g\n", b, rows_b, max_p, max_u
          if (missing || rows_a != rows_b || rows_a == 0) { print "the two runs differ in their steps" > "/dev/stderr"; exit 1 }
          if (max_p > 1e-6) { print "positions differ by more than 1e-6 m" > "/dev/stderr"; exit 1 } }
  ' "$work/eval/timeseries.csv"
  # metrics.csv and episodes.csv are printed to 6 significant digits: every
  # number equal to within 1e-6 or one unit of its last printed digit.
  for table in metrics episodes; do
    awk -F, -v a="pt_$name" -v b="c_$name" '
      function allowed(v,   e) { if (v < 0) v = -v; if (v == 0) return 1e-6
                                 e = log(v) / log(10); e = (e < 0 && e != int(e)) ? int(e) - 1 : int(e)
                                 return (10 ^ (e - 5) > 1e-6 ? 10 ^ (e - 5) : 1e-6) * 1.001 }
      $1 == a { ++na; for (i = 2; i <= NF; ++i) ref[na, i] = $i }
      $1 == b { ++nb; for (i = 2; i <= NF; ++i) { d = $i - ref[nb, i]; if (d < 0) d = -d
                  if (d > allowed(ref[nb, i])) { printf "%s %s row %d column %d: %s vs %s\n", b, FILENAME, nb, i, ref[nb, i], $i > "/dev/stderr"; bad = 1 } } }
      END { if (na != nb || na == 0 || bad) exit 1 }
    ' "$work/eval/$table.csv"
  done
  grep "^c_$name," "$work/eval/metrics.csv" | cut -d, -f1-10
done
echo "exported plugins fly like their .pt: ok"
