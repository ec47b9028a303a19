#include "recoil/pipeline/evaluation_summary.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "recoil/core/number_text.hpp"

namespace recoil::pipeline {

namespace {

struct PaperRow {
  double p_x, p_y, p_z, p_norm, effort;
};
// Table II of the paper (H = 0, T_t = 0.5 s).
const std::map<std::string, PaperRow> kPaperTable2 = {
    {"Nominal", {0.827, 0.315, 0.219, 0.912, 148}},
    {"I-Policy", {0.278, 0.161, 0.122, 0.344, 238}},
    {"IT-Policy", {0.106, 0.173, 0.101, 0.227, 148}},
};

std::string pm(const Spread& s, int precision = 3) {
  if (std::isnan(s.mean)) return "—";  // no episode had a value (aim metrics without a shot)
  return format_number(s.mean, precision) + (std::isnan(s.std) ? "" : " ± " + format_number(s.std, precision));
}

template <class F>
Spread over(const std::vector<EpisodeMetrics>& episodes, F field) {
  std::vector<double> values;
  for (const auto& m : episodes) values.push_back(field(m));
  return spread(values);
}

// An aim metric over the episodes with a shot (NaN for the others).
template <class F>
Spread over_shots(const std::vector<EpisodeMetrics>& episodes, F field) {
  std::vector<double> values;
  for (const auto& m : episodes) values.push_back(field(m));
  return spread_without_nan(values);
}

}  // namespace

const char* const kSummaryTableLegend =
    "p_x, p_y, p_z: RMSE of the position error per axis (m); ‖p‖: their norm (m); Σ_u: Σ_k ‖u(k)‖ of the\n"
    "normalised action; peak: max ‖e_p‖ after the shot (m); recovery: from the shot until ‖e_p‖ stays within\n"
    "0.1 m (s), over the episodes that settled; pitch at shot: > 0 nose down (deg); aim: angle between body x and\n"
    "aim.direction when the shot lands (deg); miss: of a straight jet at aim.target_distance_m (m); both over the\n"
    "episodes with a shot; lost: episodes that left the reward.max_error_m sphere. mean ± sample standard deviation (n − 1) over episodes. Every CSV column: columns.md.";

std::string format_number(double v, int precision) {
  if (std::isinf(v)) return "inf";
  return number_text(v, NumberFormat::fixed(precision));
}

PolicySummary summarize(const std::string& name, const std::vector<EpisodeMetrics>& episodes) {
  PolicySummary s;
  s.name = name;
  s.episodes = episodes.size();
  s.p_x = over(episodes, [](auto& m) { return m.p_x; });
  s.p_y = over(episodes, [](auto& m) { return m.p_y; });
  s.p_z = over(episodes, [](auto& m) { return m.p_z; });
  s.p_norm = over(episodes, [](auto& m) { return m.p_norm; });
  s.effort = over(episodes, [](auto& m) { return m.effort; });
  s.peak_m = over_shots(episodes, [](auto& m) { return m.peak_m; });
  // Recovery time over the episodes that settled; the others are counted apart.
  std::vector<double> recovery;
  for (const auto& m : episodes) recovery.push_back(m.recovery_s);
  s.recovery_s = finite_spread(recovery);
  s.pitch_at_shot_deg = over_shots(episodes, [](auto& m) { return m.pitch_at_shot_deg; });
  s.aim_error_deg = over_shots(episodes, [](auto& m) { return m.aim_error_deg; });
  s.aim_elevation_deg = over_shots(episodes, [](auto& m) { return m.aim_elevation_deg; });
  s.aim_azimuth_deg = over_shots(episodes, [](auto& m) { return m.aim_azimuth_deg; });
  s.miss_m = over_shots(episodes, [](auto& m) { return m.miss_m; });
  for (const auto& m : episodes) s.aim_episodes += !std::isnan(m.aim_error_deg);
  for (const auto& m : episodes) {
    s.lost += m.crashed;
    s.not_settled += std::isinf(m.recovery_s);
  }
  return s;
}

void write_metrics_csv(std::ostream& out, const std::vector<PolicySummary>& summaries) {
  // Every double to 17 significant digits: it reads back as the same value.
  out.precision(17);
  out << "policy,episodes,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std,"
         "peak_m,peak_m_std,recovery_s,recovery_s_std,pitch_at_shot_deg,pitch_at_shot_deg_std,lost,not_settled,"
         "aim_error_deg,aim_error_deg_std,aim_elevation_deg,aim_elevation_deg_std,aim_azimuth_deg,"
         "aim_azimuth_deg_std,miss_m,miss_m_std,aim_episodes\n";
  for (const auto& s : summaries) {
    out << s.name << ',' << s.episodes;
    for (const Spread& x : {s.p_x, s.p_y, s.p_z, s.p_norm, s.effort, s.peak_m, s.recovery_s, s.pitch_at_shot_deg})
      out << ',' << x.mean << ',' << x.std;
    out << ',' << s.lost << ',' << s.not_settled;
    for (const Spread& x : {s.aim_error_deg, s.aim_elevation_deg, s.aim_azimuth_deg, s.miss_m}) out << ',' << x.mean << ',' << x.std;
    out << ',' << s.aim_episodes << '\n';
  }
}

void write_episodes_csv(std::ostream& out, const std::vector<PolicyEvaluation>& runs) {
  out.precision(17);
  out << "policy,episode,p_x,p_y,p_z,p_norm,effort,peak_m,recovery_s,pitch_at_shot_deg,fire_time_s,"
         "shot_time_s,impulse_body_x_n_s,steps,lost,aim_error_deg,aim_elevation_deg,aim_azimuth_deg,miss_m\n";
  for (const auto& run : runs)
    for (size_t e = 0; e < run.episodes.size(); ++e) {
      const auto& m = run.episodes[e];
      const auto& t = run.traces[e];
      out << run.name << ',' << e << ',' << m.p_x << ',' << m.p_y << ',' << m.p_z << ',' << m.p_norm << ',' << m.effort
          << ',' << m.peak_m << ',' << m.recovery_s << ',' << m.pitch_at_shot_deg << ',' << t.fire_time_s << ','
          << t.shot_time_s << ',' << t.impulse_body_x_n_s << ',' << m.steps << ',' << (m.crashed ? 1 : 0) << ',' << m.aim_error_deg << ','
          << m.aim_elevation_deg << ',' << m.aim_azimuth_deg << ',' << m.miss_m << '\n';
    }
}

std::string summary_table(const std::vector<PolicySummary>& summaries, double aim_target_distance_m) {
  std::ostringstream table;
  char miss_heading[64];
  std::snprintf(miss_heading, sizeof miss_heading, "miss at %g m (m)", aim_target_distance_m);
  table << "| policy | p_x (m) | p_y (m) | p_z (m) | ‖p‖ (m) | Σ_u | peak (m) | recovery (s) | pitch at shot (deg) | "
           "aim (deg) | " << miss_heading << " | lost |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : summaries)
    table << "| " << s.name << " | " << pm(s.p_x) << " | " << pm(s.p_y) << " | " << pm(s.p_z) << " | " << pm(s.p_norm)
          << " | " << pm(s.effort, 0) << " | " << pm(s.peak_m, 2) << " | " << pm(s.recovery_s, 2)
          << (s.not_settled ? " (" + std::to_string(s.not_settled) + " not settled)" : std::string()) << " | "
          << pm(s.pitch_at_shot_deg, 1) << " | " << pm(s.aim_error_deg, 1) << " | " << pm(s.miss_m, 2) << " | " << s.lost << " of " << s.episodes << " |\n";
  return table.str();
}

std::string paper_table2_section(const std::vector<PolicySummary>& summaries) {
  bool any_paper = false;
  for (const auto& s : summaries) any_paper |= kPaperTable2.count(s.name) > 0;
  if (!any_paper) return "";
  std::ostringstream r;
  r << "## Beside the paper's Table II\n\n| policy | p_x | p_y | p_z | ‖p‖ | Σ_u |\n|---|---|---|---|---|---|\n";
  for (const auto& s : summaries) {
    auto it = kPaperTable2.find(s.name);
    if (it == kPaperTable2.end()) continue;
    const PaperRow& p = it->second;
    r << "| " << s.name << " (paper) | " << format_number(p.p_x) << " | " << format_number(p.p_y) << " | "
      << format_number(p.p_z) << " | " << format_number(p.p_norm) << " | " << format_number(p.effort, 0) << " |\n";
    r << "| " << s.name << " (recoil) | " << format_number(s.p_x.mean) << " | " << format_number(s.p_y.mean) << " | "
      << format_number(s.p_z.mean) << " | " << format_number(s.p_norm.mean) << " | " << format_number(s.effort.mean, 0)
      << " |\n";
  }
  r << "\nThe absolute numbers are not expected to match: the paper gives neither the impulse duration "
       "(ours: 10 ms rectangular), nor the reward constants, nor its controller gains, and it trains with "
       "rl_games on a GPU with 10 seeds. What should hold is the ordering (IT-Policy best on p_x, Nominal "
       "worst), the size of the gain and the IT-Policy's pre-tilt before the shot (pitch at shot).\n\n";
  return r.str();
}

}  // namespace recoil::pipeline
