#include "recoil/pipeline/sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/pipeline/figures.hpp"

namespace recoil::pipeline {

namespace fs = std::filesystem;

namespace {
// "1.23 ± 0.45": the mean and the standard deviation to `precision` decimals.
std::string mean_and_spread_text(const Spread& s, int precision) {
  return number_text(s.mean, NumberFormat::fixed(precision)) + " ± " +
         number_text(s.std, NumberFormat::fixed(precision));
}
}  // namespace

const std::vector<std::string> kSweepMeanMetrics = {"p_x", "p_y", "p_z", "p_norm", "effort", "peak_m", "recovery_s",
                                                    "pitch_at_shot_deg"};
// Counted over all seeds, not averaged: a seed whose policy loses the airframe shows here.
const std::vector<std::string> kSweepCountMetrics = {"episodes", "lost"};

Spread SweepGroup::spread_of(const std::string& metric) const {
  const auto found = metrics.find(metric);
  if (found == metrics.end()) return {};
  // Recovery over the seeds in which some episode settled (a finite time).
  return metric == "recovery_s" ? finite_spread(found->second) : spread(found->second);
}

long SweepGroup::total(const std::string& metric) const {
  const auto found = metrics.find(metric);
  double sum = 0;
  if (found != metrics.end())
    for (double v : found->second) sum += v;
  return static_cast<long>(sum);
}

SweepTable group_sweep_results(const std::vector<FinishedJob>& finished) {
  SweepTable table;
  for (const FinishedJob& job : finished) {
    std::vector<std::pair<std::string, std::string>> labels;
    for (const auto& [key, label] : job.labels)
      if (key != "seed") labels.emplace_back(key, label);
    auto it = std::find_if(table.groups.begin(), table.groups.end(), [&](const SweepGroup& g) { return g.labels == labels; });
    if (it == table.groups.end()) {
      table.groups.push_back({labels, {}});
      it = table.groups.end() - 1;
    }
    for (const auto& [column, value] : job.metrics)
      if (std::find(kSweepMeanMetrics.begin(), kSweepMeanMetrics.end(), column) != kSweepMeanMetrics.end() ||
          std::find(kSweepCountMetrics.begin(), kSweepCountMetrics.end(), column) != kSweepCountMetrics.end())
        it->metrics[column].push_back(value);
  }
  if (!table.groups.empty())
    for (const auto& [key, label] : table.groups[0].labels) table.axes.push_back(key);
  return table;
}

void write_summary_csv(std::ostream& out, const SweepTable& table) {
  for (const auto& key : table.axes) out << key << ',';
  out << "seeds";
  for (const auto& n : kSweepMeanMetrics) out << ',' << n << ',' << n << "_std";
  out << ",episodes,lost\n";
  for (const auto& group : table.groups) {
    for (const auto& [key, label] : group.labels) out << label << ',';
    out << group.seeds();
    for (const auto& n : kSweepMeanMetrics) {
      const Spread s = group.spread_of(n);
      out << ',' << s.mean << ',' << s.std;
    }
    out << ',' << group.total("episodes") << ',' << group.total("lost") << '\n';
  }
}

std::string sweep_markdown(const SweepTable& t) {
  std::ostringstream table;
  for (const auto& key : t.axes) table << "| " << key << " ";
  table << "| seeds | p_x (m) | p_y (m) | p_z (m) | ‖p‖ (m) | Σ_u | peak (m) | recovery (s) | pitch at shot (deg) | "
           "lost episodes |\n|";
  for (size_t k = 0; k < t.axes.size() + 10; ++k) table << "---|";
  table << '\n';
  for (const auto& group : t.groups) {
    for (const auto& [key, label] : group.labels) table << "| " << label << " ";
    table << "| " << group.seeds();
    for (const auto& n : kSweepMeanMetrics) {
      if (!group.metrics.count(n)) {
        table << " | –";
        continue;
      }
      const Spread s = group.spread_of(n);
      const int precision = n == "effort" ? 0 : n == "pitch_at_shot_deg" ? 1 : n == "peak_m" || n == "recovery_s" ? 2 : 3;
      table << " | " << mean_and_spread_text(s, precision);
    }
    if (group.metrics.count("lost") && group.metrics.count("episodes"))
      table << " | " << group.total("lost") << " of " << group.total("episodes");
    else
      table << " | –";
    table << " |\n";
  }
  // A grid over two axes (the paper's Table III shape): ‖p‖ / Σ_u, first axis down, second across.
  if (t.axes.size() == 2) {
    std::vector<std::string> down, across;
    for (const auto& group : t.groups) {
      if (std::find(down.begin(), down.end(), group.labels[0].second) == down.end()) down.push_back(group.labels[0].second);
      if (std::find(across.begin(), across.end(), group.labels[1].second) == across.end())
        across.push_back(group.labels[1].second);
    }
    table << "\n‖p‖ (m) / Σ_u, means over seeds:\n\n| " << t.axes[0] << " \\ " << t.axes[1] << " |";
    for (const auto& a : across) table << ' ' << a << " |";
    table << "\n|---|";
    for (size_t k = 0; k < across.size(); ++k) table << "---|";
    table << '\n';
    for (const auto& d : down) {
      table << "| " << d << " |";
      for (const auto& a : across) {
        const auto group = std::find_if(t.groups.begin(), t.groups.end(), [&](const SweepGroup& g) {
          return g.labels[0].second == d && g.labels[1].second == a;
        });
        if (group == t.groups.end() || !group->metrics.count("p_norm") || !group->metrics.count("effort")) {
          table << " – |";
          continue;
        }
        table << ' ' << number_text(group->spread_of("p_norm").mean, NumberFormat::fixed(3)) << " / "
              << number_text(group->spread_of("effort").mean, NumberFormat::fixed(0)) << " |";
      }
      table << '\n';
    }
  }
  return table.str();
}

namespace {

// sweep.toml, written by `recoil sweep`: the sweep's name and the training
// settings every job shares. A folder from before that file: its folder name.
struct SweepAbout {
  std::string name;
  std::vector<std::string> shared_overrides;
};

SweepAbout read_sweep_about(const std::string& sweep_dir) {
  SweepAbout about{fs::path(sweep_dir).filename().string(), {}};
  const fs::path file = fs::path(sweep_dir) / "sweep.toml";
  if (!fs::is_regular_file(file)) return about;
  const toml::table record = toml::parse(read_input_file(file.string(), "sweep record", kMaxScenarioFileBytes), file.string());
  about.name = record["name"].value_or(about.name);
  if (const toml::array* o = record["train_overrides"].as_array())
    for (const auto& v : *o) about.shared_overrides.push_back(v.value_or(std::string()));
  return about;
}

// "1.23 ± 0.45", "—" when there is nothing to average.
std::string spread_cell(const Spread& s, int precision) {
  if (std::isnan(s.mean)) return "—";
  return mean_and_spread_text(s, precision);
}

}  // namespace

SweepReport write_sweep_report(const std::string& sweep_dir, const std::string& out_option,
                               const std::function<void(const std::string&)>& warning,
                               const std::function<void(const std::string&)>& note, bool require_complete) {
  const SweepResults results = collect_sweep_results(sweep_dir);
  const SweepTable table = group_sweep_results(results.finished);
  SweepReport outcome;
  outcome.missing = results.missing.size();
  outcome.unreadable = results.unreadable.size();
  outcome.complete = results.complete();
  // Every job of jobs.csv is accounted for: the ones left out are named.
  std::string left_out;
  for (const auto& id : results.missing) left_out += (left_out.empty() ? "" : ", ") + id + " (not finished)";
  for (const auto& [id, why] : results.unreadable) left_out += (left_out.empty() ? "" : ", ") + id + " (unreadable: " + why + ")";
  outcome.coverage = std::to_string(results.finished.size()) + " of " + std::to_string(results.jobs) + " jobs";
  if (!left_out.empty() && warning) warning(outcome.coverage + "; left out: " + left_out);
  if (require_complete && !outcome.complete)
    throw std::runtime_error(sweep_dir + ": incomplete: " + outcome.coverage +
                             " finished and readable (--require-complete: no report written)");
  if (table.groups.empty())
    throw std::runtime_error(sweep_dir + ": no finished job of " + std::to_string(results.jobs) +
                             " (a job folder with DONE and eval/metrics.csv)");
  const SweepAbout about = read_sweep_about(sweep_dir);
  const std::string out_dir = out_option.empty() ? sweep_dir : out_option;
  check_output_folder(out_dir);
  fs::create_directories(out_dir);
  OutputFile summary(out_dir + "/summary.csv");
  write_summary_csv(summary.stream(), table);
  outcome.table = sweep_markdown(table);
  OutputFile report(out_dir + "/report.md");
  std::ostream& r = report.stream();
  r << "# Sweep " << about.name << "\n\n`recoil report " << sweep_dir << "`: " << outcome.coverage
    << (results.complete() ? "" : " (INCOMPLETE)")
    << "; mean ± sample standard deviation (n − 1) over training seeds of the "
    << "per-policy means over evaluation episodes. Recovery: over the seeds in which an episode "
    << "settled; lost episodes: summed over seeds.\n\n";
  if (!about.shared_overrides.empty()) {
    r << "Every job's training also sets:";
    for (const auto& o : about.shared_overrides) r << " `" << o << "`";
    r << "\n\n";
  }
  r << outcome.table << "\n";
  if (!left_out.empty()) r << "Left out of the tables: " << left_out << "\n";
  // The figure: ‖p‖ against the last axis, a line per value of the first.
  if (table.axes.size() == 1 || table.axes.size() == 2) {
    std::vector<SweepSeries> series;
    for (const auto& group : table.groups) {
      const std::string name = table.axes.size() == 2 ? group.labels[0].second : "";
      auto it = std::find_if(series.begin(), series.end(), [&](const SweepSeries& x) { return x.name == name; });
      if (it == series.end()) {
        series.push_back({name, {}, {}, {}});
        it = series.end() - 1;
      }
      if (!group.metrics.count("p_norm")) continue;
      const Spread s = group.spread_of("p_norm");
      it->labels.push_back(group.labels.back().second);
      it->mean_m.push_back(s.mean);
      it->std_m.push_back(s.std);
    }
    try {
      outcome.figure = write_sweep_plot(out_dir, "Sweep " + about.name + ": position error", table.axes.back(), series);
      r << "![‖p‖ against " << table.axes.back() << "](p_norm.png)\n";
    } catch (const std::exception& e) {
      if (note) note(std::string("report: no figure: ") + e.what());
    }
  }
  // Jobs evaluated with the aim metrics (metrics.csv's aim_error_deg):
  // p_x against the aim error, one point per job.
  const auto series_of = [](const FinishedJob& job) {
    std::string series;
    for (const auto& [key, label] : job.labels)
      if (key != "seed") series += (series.empty() ? "" : ", ") + key + " = " + label;
    return series;
  };
  std::vector<ParetoPoint> pareto;
  for (const FinishedJob& job : results.finished) {
    const auto aim = job.metrics.find("aim_error_deg"), p_x = job.metrics.find("p_x");
    if (aim == job.metrics.end() || p_x == job.metrics.end() || !std::isfinite(aim->second)) continue;
    pareto.push_back({series_of(job), p_x->second, aim->second});
  }
  if (!pareto.empty()) {
    // The aim at the shot per group, over seeds (jobs evaluated without a shot are left out).
    r << "\nAim at the shot, mean ± std over seeds of each seed's mean over the episodes with a shot:\n\n"
         "| group | seeds | aim error (deg) | miss (m) |\n|---|---|---|---|\n";
    std::vector<std::string> groups;
    for (const auto& p : pareto)
      if (std::find(groups.begin(), groups.end(), p.series) == groups.end()) groups.push_back(p.series);
    for (const auto& group : groups) {
      std::vector<double> aim, miss;
      for (const FinishedJob& job : results.finished) {
        const auto a = job.metrics.find("aim_error_deg"), m = job.metrics.find("miss_m");
        if (series_of(job) != group || a == job.metrics.end() || !std::isfinite(a->second)) continue;
        aim.push_back(a->second);
        if (m != job.metrics.end()) miss.push_back(m->second);
      }
      r << "| " << (group.empty() ? "all" : group) << " | " << aim.size() << " | " << spread_cell(spread(aim), 2) << " | "
        << spread_cell(spread(miss), 3) << " |\n";
    }
    try {
      const std::string png =
          write_pareto_plot(out_dir, "Sweep " + about.name + ": p_x against the aim error at the shot, one point per job", pareto);
      r << "\n![p_x against the aim error at the shot, one point per job](aim_pareto.png)\n";
      outcome.figure += (outcome.figure.empty() ? "" : ", ") + png;
    } catch (const std::exception& e) {
      if (note) note(std::string("report: no aim figure: ") + e.what());
    }
  }
  summary.commit();
  write_data_dictionary(out_dir, {"summary.csv"});
  report.commit();
  return outcome;
}

}  // namespace recoil::pipeline
