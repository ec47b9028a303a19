// bound_ratio.png (OUT/plot_data/ holds its data and script).
#pragma once

#include <string>
#include <vector>

namespace recoil::bound {

// ratio[row][column]: a controller's `metric` over the bound's on a condition
// (log colour scale 1 … 100; NaN, no ratio: '—'); lost[row][column] marks lost episodes. Returns
// the file; throws if gnuplot fails.
std::string write_ratio_plot(const std::string& out_dir, const std::string& metric, const std::vector<std::string>& rows,
                             const std::vector<std::string>& columns, const std::vector<std::vector<double>>& ratio,
                             const std::vector<std::vector<int>>& lost);

}  // namespace recoil::bound
