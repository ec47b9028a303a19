#include "recoil/learning/train_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "recoil/core/input_file.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/pipeline/figures.hpp"

namespace recoil::learning {

namespace {

std::string number(double v, int decimals) {
  if (std::isnan(v)) return "—";
  return number_text(v, NumberFormat::fixed(decimals));
}

// The summary's row of the shipped check; none without a check.
std::string best_check_row(const std::optional<QualityScore>& best) {
  if (!best) return "| shipped policy (policy.pt): the best quality check | none |\n";
  const QualityScore& b = *best;
  std::string aim;
  if (std::isfinite(b.aim_error_deg)) {
    aim = ", aim " + number(b.aim_error_deg, 2) + "°";
    if (std::isfinite(b.worst_aim_error_deg)) aim += " (worst " + number(b.worst_aim_error_deg, 2) + "°)";
    if (b.off_aim) aim += " (off aim)";
  }
  return "| shipped policy (policy.pt): the best quality check | epoch " + std::to_string(b.epoch) + ": p_x " +
         number(b.p_x_m, 3) + " m" + (std::isfinite(b.p_norm_m) ? ", ‖p‖ " + number(b.p_norm_m, 3) + " m" : "") + ", " +
         std::to_string(b.lost) + " episodes lost" + aim + " |\n";
}

}  // namespace

std::string describe_training(const TrainingDigest& d, const std::string& scenario_file, const std::string& out_dir) {
  char text[512];
  std::snprintf(text, sizeof text,
                "%s: %u epochs, %llu samples in %.0f s, final return %.2f (mean of the last %u epochs; last epoch %.2f)",
                scenario_file.c_str(), d.epochs, static_cast<unsigned long long>(d.samples), d.wall_s, d.final_return,
                kFinalReturnEpochs, d.last_return);
  std::string line = text;
  if (!d.kl_spikes.empty()) line += ", " + std::to_string(d.kl_spikes.size()) + " KL spikes";
  line += " -> " + out_dir + "/policy.pt; summary.md, training.png";
  if (std::isfinite(d.best_eval_return)) {
    std::snprintf(text, sizeof text, "\n  best mean-action evaluation %.2f at epoch %u -> ", d.best_eval_return,
                  d.best_eval_epoch);
    line += text + out_dir + "/policy_best.pt";
  }
  if (d.quality_checks > 0) {
    std::snprintf(text, sizeof text, "\n  quality check at epoch %u: p_x %.3f m, %u of the episodes lost",
                  d.last_quality_epoch, d.last_quality_p_x_m, d.last_quality_lost);
    line += text;
    if (d.best_quality) {
      std::snprintf(text, sizeof text, "\n  policy.pt is the best quality check's policy: epoch %u, p_x %.3f m, %u lost",
                    d.best_quality->epoch, d.best_quality->p_x_m, d.best_quality->lost);
      line += text;
    }
    if (d.stop_at_p_x_m > 0) {
      if (d.quality_met_epoch > 0)
        std::snprintf(text, sizeof text, "; p_x <= %g m first at epoch %u, after %.1f s", d.stop_at_p_x_m,
                      d.quality_met_epoch, d.quality_met_wall_s);
      else
        std::snprintf(text, sizeof text, "; p_x <= %g m not reached", d.stop_at_p_x_m);
      line += text;
    }
  }
  return line;
}

TrainingDigest digest_train_log(const std::string& path, double kl_threshold, const CheckRanking& ranking) {
  const double stop_at_p_x_m = ranking.stop_at_p_x_m;
  const AimLimits aim_limits{ranking.max_aim_error_deg, ranking.max_worst_aim_error_deg};
  const QualityMetric metric = ranking.metric;
  std::ifstream in = open_input_file(path, "training log", kMaxRunTableBytes);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty training log");
  const std::vector<std::string> header = csv_cells(line);
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  for (const char* needed : {"epoch", "samples", "wall_s", "mean_return", "kl"})
    if (!column.count(needed)) throw std::runtime_error(path + ": no column '" + needed + "'");

  TrainingDigest d;
  d.kl_threshold = kl_threshold;
  d.stop_at_p_x_m = stop_at_p_x_m;
  d.best_eval_return = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<uint32_t, double>> returns;  // epoch, mean_return (finite only)
  std::vector<std::pair<uint32_t, double>> kls;
  size_t number_of_line = 1;
  auto value = [&](const std::vector<std::string>& cells, const std::string& name) {
    const auto it = column.find(name);
    if (it == column.end()) return std::numeric_limits<double>::quiet_NaN();
    if (it->second >= cells.size())
      throw std::runtime_error(path + ":" + std::to_string(number_of_line) + ": too few cells");
    return std::strtod(cells[it->second].c_str(), nullptr);
  };
  while (std::getline(in, line)) {
    ++number_of_line;
    if (line.empty()) continue;
    const std::vector<std::string> cells = csv_cells(line);
    const auto epoch = static_cast<uint32_t>(value(cells, "epoch"));
    d.epochs = epoch;
    d.samples = static_cast<uint64_t>(value(cells, "samples"));
    d.wall_s = value(cells, "wall_s");
    const double r = value(cells, "mean_return");
    if (std::isfinite(r)) returns.emplace_back(epoch, r);
    kls.emplace_back(epoch, value(cells, "kl"));
    for (const char* part : {"sim_s", "inference_s", "update_s"}) {
      const double s = value(cells, part);
      if (!std::isfinite(s)) continue;
      (std::string(part) == "sim_s" ? d.sim_s : std::string(part) == "inference_s" ? d.inference_s : d.update_s) += s;
    }
    const double e = value(cells, "eval_return");
    if (std::isfinite(e) && !(e <= d.best_eval_return)) {
      d.best_eval_return = e;
      d.best_eval_epoch = epoch;
    }
    const double quality = value(cells, "quality_p_x_m");
    if (std::isfinite(quality)) {
      const double lost = value(cells, "quality_lost");
      ++d.quality_checks;
      d.last_quality_epoch = epoch;
      d.last_quality_p_x_m = quality;
      d.last_quality_lost = std::isfinite(lost) ? static_cast<uint32_t>(lost) : 0;
      const double aim = value(cells, "quality_aim_error_deg");
      const double norm = value(cells, "quality_p_norm_m");
      const double worst_aim = value(cells, "quality_worst_aim_error_deg");
      const QualityScore check{epoch,     quality, d.last_quality_lost, aim, is_off_aim(aim, worst_aim, aim_limits),
                               norm,      worst_aim, value(cells, "quality_target_ratio")};
      if (!d.best_quality || better_quality(check, *d.best_quality, metric)) d.best_quality = check;
      if (stop_at_p_x_m > 0 && d.quality_met_epoch == 0 && d.last_quality_lost == 0 && !check.off_aim &&
          quality <= stop_at_p_x_m) {
        d.quality_met_epoch = epoch;
        d.quality_met_wall_s = d.wall_s;
        d.quality_met_p_x_m = quality;
      }
    }
  }
  if (d.epochs == 0) throw std::runtime_error(path + ": no epochs in the training log");
  if (!returns.empty()) {
    const size_t from = returns.size() > kFinalReturnEpochs ? returns.size() - kFinalReturnEpochs : 0;
    double sum = 0;
    for (size_t i = from; i < returns.size(); ++i) sum += returns[i].second;
    d.final_return = sum / static_cast<double>(returns.size() - from);
    d.last_return = returns.back().second;
  } else {
    d.final_return = d.last_return = std::numeric_limits<double>::quiet_NaN();
  }
  auto return_at = [&](uint32_t epoch) {
    for (const auto& [e, r] : returns)
      if (e == epoch) return r;
    return std::numeric_limits<double>::quiet_NaN();
  };
  for (const auto& [epoch, kl] : kls)
    if (kl > kKlSpikeFactor * kl_threshold) d.kl_spikes.push_back({epoch, kl, return_at(epoch), return_at(epoch + 1)});
  return d;
}

std::string training_summary_markdown(const TrainingDigest& d) {
  std::ostringstream m;
  m << "# Training summary\n\n"
    << "| | |\n|---|---|\n"
    << "| epochs | " << d.epochs << " |\n"
    << "| samples | " << d.samples << " |\n"
    << "| wall time | " << number(d.wall_s, 1) << " s |\n"
    << "| final return (mean of the last " << kFinalReturnEpochs << " epochs' mean return) | "
    << number(d.final_return, 1) << " |\n"
    << "| last epoch's mean return | " << number(d.last_return, 1) << " |\n";
  if (std::isfinite(d.best_eval_return))
    m << "| best mean-action evaluation | " << number(d.best_eval_return, 1) << " at epoch " << d.best_eval_epoch
      << " (policy_best.pt) |\n";
  if (d.quality_checks > 0) {
    m << "| last quality check (train.quality_scenario) | epoch " << d.last_quality_epoch << ": p_x "
      << number(d.last_quality_p_x_m, 3) << " m, " << d.last_quality_lost << " episodes lost |\n"
      << best_check_row(d.best_quality);
    if (d.stop_at_p_x_m > 0)
      m << "| time to quality (p_x ≤ " << number(d.stop_at_p_x_m, 3) << " m, none lost) | "
        << (d.quality_met_epoch > 0 ? "epoch " + std::to_string(d.quality_met_epoch) + ", " +
                                          number(d.quality_met_wall_s, 1) + " s (p_x " +
                                          number(d.quality_met_p_x_m, 3) + " m)"
                                    : std::string("not reached"))
        << " |\n";
  }
  const double total = d.sim_s + d.inference_s + d.update_s;
  if (total > 0)
    m << "| time split | simulation " << number(100 * d.sim_s / total, 0) << " %, network inference "
      << number(100 * d.inference_s / total, 0) << " %, PPO update " << number(100 * d.update_s / total, 0)
      << " % |\n";
  m << "\nThe mean return of an epoch is over the training episodes that ended in it, flown by the stochastic "
       "policy; one epoch's value is noisy, hence the mean over the last epochs.\n\n";
  if (d.kl_spikes.empty()) {
    m << "No KL spike (no epoch with kl > " << kKlSpikeFactor << " × train.kl_threshold = "
      << number(kKlSpikeFactor * d.kl_threshold, 3) << ").\n";
  } else {
    std::vector<KlSpike> worst = d.kl_spikes;
    std::sort(worst.begin(), worst.end(), [](const KlSpike& a, const KlSpike& b) { return a.kl > b.kl; });
    if (worst.size() > 5) worst.resize(5);
    m << "**" << d.kl_spikes.size() << " KL spike" << (d.kl_spikes.size() > 1 ? "s" : "") << "** (epochs with kl > "
      << kKlSpikeFactor << " × train.kl_threshold = " << number(kKlSpikeFactor * d.kl_threshold, 3)
      << "): an update that moved the policy far; the return often dips after one. The largest:\n\n"
      << "| epoch | kl | mean return then | the epoch after |\n|---|---|---|---|\n";
    for (const auto& s : worst)
      m << "| " << s.epoch << " | " << number(s.kl, 3) << " | " << number(s.return_at, 1) << " | "
        << number(s.return_after, 1) << " |\n";
  }
  return m.str();
}

TrainingDigest write_training_summary(const TrainConfig& config, const std::string& out_dir,
                                      const std::function<void(const std::string&)>& warning) {
  const double kl_threshold = config.kl_threshold;
  TrainingDigest digest = digest_train_log(
      out_dir + "/train_log.csv", kl_threshold,
      {.stop_at_p_x_m = config.stop_at_p_x_m,
       .max_aim_error_deg = config.quality_max_aim_error_deg,
       .max_worst_aim_error_deg = config.quality_max_worst_aim_error_deg,
       .metric = config.quality_metric});
  if (const std::optional<QualityScore> best =
          digest.quality_checks > 0 ? read_best_quality_record(out_dir) : std::nullopt) {
    digest.best_quality = best;
  }
  OutputFile summary_md(out_dir + "/summary.md");
  summary_md.stream() << training_summary_markdown(digest);
  summary_md.commit();
  try {
    pipeline::write_training_plot(out_dir, kl_threshold, kKlSpikeFactor, digest.quality_checks > 0,
                                  config.stop_at_p_x_m);
  } catch (const std::exception& e) {
    if (warning) warning(std::string("no training.png: ") + e.what());
  }
  return digest;
}

}  // namespace recoil::learning
