// PNG figures of an evaluation, drawn by gnuplot (pngcairo) from data files
// written beside them, so a reader can re-plot them any other way.
#pragma once

#include <string>
#include <vector>

#include "recoil/pipeline/evaluation.hpp"

namespace recoil::pipeline {

struct TrainingCurve {
  std::string name;
  std::string train_log_csv;  // a train_log.csv with columns samples, mean_return
  std::string conditions;     // what it was trained with, for the legend ("" = unknown)
};

// The choices the figures make, apart from the drawing.
struct TimeWindow {
  double begin_s = 0, end_s = 0;
};
// The time plots' zoom on the shot: from 1 s before the warning (fire_s) to
// 4 s after the shot lands (shot_s), inside [0, end_s]; the whole episode
// when there is no shot (inf).
TimeWindow shot_zoom_window(double fire_s, double shot_s, double end_s);
// Which traces set the plots' ranges: those that stayed inside the e_m
// sphere (all of them when none did), so that a lost airframe does not
// squash the others' curves to flat lines.
std::vector<bool> traces_that_set_ranges(const std::vector<const EpisodeTrace*>& traces);
// The snapshot strip's "largest deviation": the step, at or after
// first_step, of the largest x–z distance from the set point over the given
// traces (the earliest of equal ones); first_step when none is longer.
size_t largest_deviation_step(const std::vector<const EpisodeTrace*>& traces, size_t first_step);

// Writes DIR/position_error.png, actions.png, snapshots.png, aim_window.png
// (aim error against time from the shot, mean ± std over every episode with a
// shot, one band per policy) and, if curves are given, training_curves.png. Returns the files made; throws if gnuplot fails.
// `episode` selects which of the shared episodes the time plots show.
std::vector<std::string> write_evaluation_plots(const std::string& out_dir, const std::vector<PolicyEvaluation>& runs,
                                                const Scenario& scenario, const std::vector<TrainingCurve>& curves,
                                                uint32_t episode = 0);

// One line of a sweep figure: ‖p‖ (mean and standard deviation over seeds)
// at each value of the sweep's last axis.
struct SweepSeries {
  std::string name;                 // a value of the first axis ("H10"), or "" with one axis
  std::vector<std::string> labels;  // values of the last axis, in order
  std::vector<double> mean_m, std_m;
};

// Writes DIR/p_norm.png: ‖p‖ against the last axis, one line per series, log
// scale, error bars over seeds. Returns the file; throws if gnuplot fails.
// DIR/training.png from DIR/train_log.csv: return (and evaluations), episode
// length, losses, KL against the schedule's thresholds, learning rate,
// entropy, time split; with quality checks in the log, their p_x against
// stop_at_p_x_m (drawn when > 0). Returns the file.
std::string write_training_plot(const std::string& out_dir, double kl_threshold, double kl_spike_factor,
                                bool quality_checks = false, double stop_at_p_x_m = 0);

// One point of the aim Pareto figure: a job's p_x and aim error at the shot.
struct ParetoPoint {
  std::string series;  // the job's labels but the seed ("aim_weight=10")
  double p_x_m = 0, aim_error_deg = 0;
};
// Writes DIR/aim_pareto.png: p_x against the aim error at the shot, one point
// per job, a colour per series. Returns the file; throws if gnuplot fails.
std::string write_pareto_plot(const std::string& out_dir, const std::string& title, const std::vector<ParetoPoint>& points);

std::string write_sweep_plot(const std::string& out_dir, const std::string& title, const std::string& x_label,
                             const std::vector<SweepSeries>& series);

// Writes DIR/NAME.png: a heat map of values[row][column] on a log colour
// scale (0.01 … 10), each cell labelled with its value and, where marked[row][column]
// is not 0, "✗ k". Returns the file; throws if gnuplot fails.
std::string write_heatmap_plot(const std::string& out_dir, const std::string& name, const std::string& title,
                               const std::vector<std::string>& rows, const std::vector<std::string>& columns,
                               const std::vector<std::vector<double>>& values, const std::vector<std::vector<int>>& marked);

}  // namespace recoil::pipeline
