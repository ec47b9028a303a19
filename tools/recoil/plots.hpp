// PNG figures of an evaluation, drawn by gnuplot (pngcairo) from data files
// written beside them, so a reader can re-plot them any other way.
#pragma once

#include <string>
#include <vector>

#include "recoil/core/evaluation.hpp"

namespace recoil::cli {

struct TrainingCurve {
  std::string name;
  std::string train_log_csv;  // a train_log.csv with columns samples, mean_return
};

// Writes DIR/position_error.png, actions.png, snapshots.png and, if curves
// are given, training_curves.png. Returns the files made; throws if gnuplot fails.
// `episode` selects which of the shared episodes the time plots show.
std::vector<std::string> write_evaluation_plots(const std::string& out_dir, const std::vector<PolicyEvaluation>& runs,
                                                const Scenario& scenario, const std::vector<TrainingCurve>& curves,
                                                uint32_t episode = 0);

}  // namespace recoil::cli
