#include "recoil/pipeline/figures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "recoil/core/number_text.hpp"
#include "recoil/pipeline/child_process.hpp"

namespace recoil::pipeline {

namespace {

namespace fs = std::filesystem;

const char* const kColours[] = {"#1b5e9e", "#d1495b", "#2e933c", "#8e44ad", "#e08e0b", "#444444"};

constexpr size_t kColourCount = sizeof(kColours) / sizeof(kColours[0]);

std::string colour(size_t i) { return kColours[i % kColourCount]; }

// A line's colour and dash: past the six colours the lines repeat them dashed,
// then dotted (recoil run draws eleven policies), so no two lines look alike.
std::string line_style(size_t i) { return "lc rgb '" + colour(i) + "' dt " + std::to_string(1 + (i / kColourCount) % 3); }

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// Writes the script, runs gnuplot on it (its messages in gnuplot.log beside
// the script, this run's only) and checks that every expected figure came out non-empty.
void run_gnuplot(const fs::path& script, const std::string& text, const std::vector<std::string>& expected) {
  std::ofstream(script) << text;
  const fs::path log = script.parent_path() / "gnuplot.log";
  std::ofstream(log, std::ios::trunc).close();  // run_child appends
  const std::string gnuplot = find_on_path("gnuplot");
  std::string problem;
  if (gnuplot.empty()) problem = "gnuplot failed on " + script.string() + ": no gnuplot on the PATH";
  else if (!run_child({gnuplot, script.string()}, log.string()).ok())
    problem = "gnuplot failed on " + script.string() + " (see " + log.string() + ")";
  for (const auto& file : expected)
    if (problem.empty() && (!fs::exists(file) || fs::file_size(file) == 0)) problem = "plot not written: " + file;
  if (!problem.empty()) {
    // None of them is left to look like a figure: gnuplot leaves empty or partial files.
    for (const auto& file : expected) {
      std::error_code ec;
      fs::remove(file, ec);
    }
    throw std::runtime_error(problem);
  }
}

// Marks the warning window (shaded) and the shot (red dashed line) on the next plot.
std::string event_marks(double fire_s, double expected_s, double shot_s) {
  std::ostringstream g;
  g << "unset object; unset arrow\n";
  if (std::isfinite(fire_s)) {
    g << "set object 1 rect from " << fire_s << ", graph 0 to " << expected_s
      << ", graph 1 behind fc rgb '#fbe9b7' fs solid 1.0 noborder\n";
    g << "set arrow 1 from " << shot_s << ", graph 0 to " << shot_s << ", graph 1 nohead lc rgb '#c0392b' dt 2 lw 1.5\n";
  }
  return g.str();
}

}  // namespace

TimeWindow shot_zoom_window(double fire_s, double shot_s, double end_s) {
  // From 1 s before the warning to 4 s after the shot.
  return {std::isfinite(fire_s) ? std::max(0.0, fire_s - 1.0) : 0.0,
          std::isfinite(shot_s) ? std::min(end_s, shot_s + 4.0) : end_s};
}

std::vector<bool> traces_that_set_ranges(const std::vector<const EpisodeTrace*>& traces) {
  bool any_stayed = false;
  for (const EpisodeTrace* t : traces) any_stayed |= !t->crashed;
  std::vector<bool> sets;
  for (const EpisodeTrace* t : traces) sets.push_back(!any_stayed || !t->crashed);
  return sets;
}

size_t largest_deviation_step(const std::vector<const EpisodeTrace*>& traces, size_t first_step) {
  size_t peak_step = first_step;
  double peak = -1;
  for (const EpisodeTrace* t : traces)
    for (size_t k = first_step; k < t->position_m.size(); ++k) {
      const double d = std::hypot(t->position_m[k][0], t->position_m[k][2]);
      if (d > peak) {  // the first step of the largest, earliest trace first
        peak = d;
        peak_step = k;
      }
    }
  return peak_step;
}

std::vector<std::string> write_evaluation_plots(const std::string& out_dir, const std::vector<PolicyEvaluation>& runs,
                                                const Scenario& scenario, const std::vector<TrainingCurve>& curves,
                                                uint32_t episode) {
  if (runs.empty()) return {};
  const fs::path dir(out_dir);
  const fs::path data_dir = dir / "plot_data";
  fs::create_directories(data_dir);
  const EpisodeTrace& reference = runs[0].traces.at(episode);
  const double fire_s = reference.fire_time_s;
  const double expected_s = fire_s + scenario.shot.lead_time_s;
  const double shot_s = reference.shot_time_s;
  const double dt = reference.dt_s;

  // One data file per policy: t ex ey ez f_a w_rx w_ry pitch_deg trigger
  std::vector<std::string> data_files;
  for (const auto& run : runs) {
    const EpisodeTrace& t = run.traces.at(episode);
    const double thrust_scale = t.max_collective_thrust_n, rate_scale = t.max_body_rate_rad_s;  // this policy's own
    const fs::path file = data_dir / (run.name + ".dat");
    std::ofstream out(file);
    out << "# t_s e_x_m e_y_m e_z_m f_a_n w_ref_x_rad_s w_ref_y_rad_s pitch_deg trigger\n";
    for (size_t k = 0; k < t.position_m.size(); ++k)
      out << k * dt << ' ' << t.position_m[k][0] << ' ' << t.position_m[k][1] << ' ' << t.position_m[k][2] << ' '
          << t.action[k][0] * thrust_scale << ' ' << t.action[k][1] * rate_scale << ' ' << t.action[k][2] * rate_scale
          << ' ' << t.pitch_rad[k] * 180.0 / M_PI << ' ' << t.trigger[k] << '\n';
    data_files.push_back(file.string());
  }

  // A policy that lost the airframe would squash everyone else's curves to a
  // flat line: the ranges follow the policies that stayed (all, if none did),
  // and the legend says when the others left the e_m sphere.
  std::vector<const EpisodeTrace*> shown;
  for (const auto& run : runs) shown.push_back(&run.traces.at(episode));
  const std::vector<bool> ranged = traces_that_set_ranges(shown);
  auto sets_range = [&](size_t i) { return ranged[i]; };
  std::vector<std::string> titles;
  for (const auto& run : runs) {
    const EpisodeTrace& t = run.traces.at(episode);
    std::string title = run.name;
    if (t.crashed) title += " (lost at t = " + std::to_string(t.position_m.size() * t.dt_s).substr(0, 4) + " s)";
    titles.push_back(title);
  }

  std::ostringstream g;
  g << "set terminal pngcairo size 1200,900 font 'Sans,11' linewidth 1.5\n"
    << "set grid lc rgb '#dddddd'\nset key top right box opaque\nset lmargin 12\n";
  size_t longest = 0;  // steps of the longest trace: the reference may be one that was lost early
  for (const auto& run : runs) longest = std::max(longest, run.traces.at(episode).position_m.size());
  const double t_end = longest * dt;
  const TimeWindow zoom = shot_zoom_window(fire_s, shot_s, t_end);
  const double t0 = zoom.begin_s, t1 = zoom.end_s;
  // Column values of every policy inside the zoom, for a y-range that shows
  // at least ±min_half_range (so numerical noise is not blown up to full height).
  auto value = [&](const EpisodeTrace& t, size_t k, int column) {
    switch (column) {
      case 2: case 3: case 4: return t.position_m[k][column - 2];
      case 5: return t.action[k][0] * t.max_collective_thrust_n;
      case 6: case 7: return t.action[k][column - 5] * t.max_body_rate_rad_s;
      default: return t.pitch_rad[k] * 180.0 / M_PI;
    }
  };
  auto panel_plot = [&](int column, const std::string& ylabel, double min_half_range) {
    double lo = -min_half_range, hi = min_half_range;
    for (size_t i = 0; i < runs.size(); ++i) {
      if (!sets_range(i)) continue;
      const EpisodeTrace& t = runs[i].traces.at(episode);
      for (size_t k = 0; k < t.position_m.size(); ++k) {
        if (k * dt < t0 || k * dt > t1) continue;
        lo = std::min(lo, value(t, k, column));
        hi = std::max(hi, value(t, k, column));
      }
    }
    const double pad = 0.05 * (hi - lo);
    g << "set yrange [" << lo - pad << ":" << hi + pad << "]\nset ylabel " << quoted(ylabel) << "\n"
      << event_marks(fire_s, expected_s, shot_s) << "plot ";
    for (size_t i = 0; i < runs.size(); ++i)
      g << (i ? ", " : "") << quoted(data_files[i]) << " using 1:" << column << " with lines lw 2 " << line_style(i)
        << " title " << quoted(titles[i]) << " noenhanced";  // "it_aim", not it with subscript a
    g << "\n";
  };

  const std::string position_png = (dir / "position_error.png").string();
  g << "set output " << quoted(position_png) << "\nset xrange [" << t0 << ":" << t1 << "]\n"
    << "set multiplot layout 3,1 title 'Position error, episode " << episode
    << " (shaded: warning o_t on; red dashed: shot lands)'\n";
  panel_plot(2, "e_x (m)", 0.05);
  panel_plot(3, "e_y (m)", 0.05);
  g << "set xlabel 'time (s)'\n";
  panel_plot(4, "e_z (m)", 0.05);
  g << "unset multiplot\nunset xlabel\n";

  const std::string actions_png = (dir / "actions.png").string();
  g << "set output " << quoted(actions_png) << "\n"
    << "set multiplot layout 4,1 title 'Actions and attitude, episode " << episode << "'\n";
  panel_plot(5, "f_a (N, no gravity)", 1.0);
  panel_plot(6, "ω_{ref,x} (rad/s)", 0.1);
  panel_plot(7, "ω_{ref,y} (rad/s)", 0.1);
  g << "set xlabel 'time (s)'\n";
  panel_plot(8, "pitch (deg)", 1.0);
  g << "unset multiplot\nunset xlabel\nset xrange [*:*]\nset yrange [*:*]\n";

  // Side views (x–z) at four moments, as the paper's snapshot strip.
  const size_t n = longest;
  auto step_at = [&](double time_s) { return std::min(n - 1, static_cast<size_t>(std::max(0.0, std::floor(time_s / dt + 1e-9)))); };
  std::vector<const EpisodeTrace*> counted;
  for (size_t i = 0; i < runs.size(); ++i)
    if (sets_range(i)) counted.push_back(&runs[i].traces.at(episode));  // a lost airframe's distance is not the moment to show
  const size_t peak_step = largest_deviation_step(counted, std::isfinite(shot_s) ? step_at(shot_s) : 0);
  struct Moment {
    std::string label;
    size_t step;
  };
  std::vector<Moment> moments;
  if (std::isfinite(shot_s)) {
    moments = {{"(a) warning on", step_at(fire_s) + 1},
               {"(b) just before the shot", step_at(shot_s)},
               {"(c) largest deviation", peak_step},
               {"(d) settling, shot + 2 s", step_at(shot_s + 2.0)}};
  } else {
    moments = {{"start", 0}, {"t = 2 s", step_at(2.0)}, {"t = 5 s", step_at(5.0)}, {"end", n - 1}};
  }
  const double arm_m = scenario.airframe.arm_length_m;
  const std::string snapshots_png = (dir / "snapshots.png").string();
  // One row per policy, so that no airframe hides another; each panel
  // centred on the set point, wide enough for the recoil's drift.
  const size_t rows = runs.size(), columns = moments.size();
  g << "set output " << quoted(snapshots_png) << "\nset terminal pngcairo size 1600," << 100 + 230 * rows
    << " font 'Sans,11'\n"
    << "set multiplot layout " << rows << "," << columns
    << " title 'Side view (x right, z up) at key moments of episode " << episode
    << ": the airframe (bar, arm to arm), its thrust axis (arrow) and the set point (+); the recoil pushes towards −x'\n"
    << "set size ratio -1\nset xrange [-2.2:1.2]\nset yrange [-0.9:0.9]\nset xtics 0.5\nset ytics 0.5\n"
    << "unset object; unset arrow\nunset key\nset lmargin 10\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    const EpisodeTrace& t = runs[i].traces.at(episode);
    for (size_t m = 0; m < moments.size(); ++m) {
      const auto& moment = moments[m];
      const bool top = i == 0, bottom = i + 1 == runs.size(), left = m == 0;
      g << "set title " << quoted(top ? moment.label + ", t = " + std::to_string(moment.step * dt).substr(0, 5) + " s" : "")
        << "\nset xlabel " << quoted(bottom ? "x (m)" : "") << "\nset ylabel "
        << quoted(left ? titles[i] + ": z (m)" : "") << " tc rgb '" << colour(i) << "' noenhanced\n";
      if (moment.step >= t.position_m.size()) {  // lost before this moment: say so instead of an empty panel
        g << "set label 1 'lost at t = " << std::to_string(t.position_m.size() * dt).substr(0, 4)
          << " s' at graph 0.5, graph 0.5 center tc rgb '" << colour(i) << "'\n"
          << "plot '-' with points pt 1 ps 3 lc rgb 'black'\n0 0\ne\nunset label 1\n";
        continue;
      }
      const size_t k = moment.step;
      const double x = t.position_m[k][0], z = t.position_m[k][2], pitch = t.pitch_rad[k];
      const bool in_view = x > -2.2 + arm_m && x < 1.2 - arm_m && std::abs(z) < 0.9 - arm_m;
      if (!in_view) {  // drifted out of the panel: where it is, instead of an empty panel
        char where[96];
        std::snprintf(where, sizeof where, "out of view: x = %.1f m, z = %.1f m", x, z);
        g << "set label 1 '" << where << "' at graph 0.5, graph 0.5 center tc rgb '" << colour(i) << "'\n";
      }
      g << "plot '-' with points pt 1 ps 3 lc rgb 'black', '-' with lines lw 4 lc rgb '" << colour(i)
        << "', '-' with vectors head filled lw 2 lc rgb '" << colour(i) << "'\n0 0\ne\n";
      // Body x in the x–z plane is (cos θ, −sin θ); body z is (sin θ, cos θ).
      g << x - arm_m * std::cos(pitch) << ' ' << z + arm_m * std::sin(pitch) << '\n'
        << x + arm_m * std::cos(pitch) << ' ' << z - arm_m * std::sin(pitch) << "\ne\n";
      g << x << ' ' << z << ' ' << 0.35 * std::sin(pitch) << ' ' << 0.35 * std::cos(pitch) << "\ne\n";
      if (!in_view) g << "unset label 1\n";
    }
  }
  g << "unset multiplot\n";

  // Aim error around the shot, every episode with a shot: from before the
  // earliest warning start to 0.3 s after the shot.
  const std::string aim_png = (dir / "aim_window.png").string();
  {
    const double before_s = scenario.shot.lead_time_s + scenario.shot.jitter_s + 0.1, after_s = 0.3;
    g << "reset\nset terminal pngcairo size 1000,550 font 'Sans,11' linewidth 1.5\nset output " << quoted(aim_png) << "\n"
      << "set grid lc rgb '#dddddd'\nset key top left box opaque\nset xrange [" << -before_s << ":" << after_s << "]\n"
      << "set xlabel 'time from the shot (s)'\nset ylabel 'aim error: body x against aim.direction (deg)'\n"
      << "set yrange [0:*]\nset style fill transparent solid 0.2 noborder\n"
      << "set arrow 1 from 0, graph 0 to 0, graph 1 nohead lc rgb '#c0392b' dt 2 lw 1.5\n"
      << "set arrow 2 from " << -scenario.shot.lead_time_s << ", graph 0 to " << -scenario.shot.lead_time_s
      << ", graph 1 nohead lc rgb '#777777' dt 3 lw 1.5\n"
      << "set title \"Aim error around the shot: mean ± std over the episodes with a shot, per policy\\n"
         "red dashed: the shot lands; grey dotted: the warning comes on (on average, T_t before)\"\nplot ";
    for (size_t i = 0; i < runs.size(); ++i) {
      const AimWindowCurve curve = aim_error_around_shot(runs[i].traces, before_s, after_s);
      const fs::path file = data_dir / (runs[i].name + "_aim.dat");
      std::ofstream out(file);
      out << "# time_from_shot_s aim_error_mean_deg aim_error_std_deg episodes\n";
      for (size_t k = 0; k < curve.time_from_shot_s.size(); ++k)
        out << curve.time_from_shot_s[k] << ' ' << curve.mean_deg[k] << ' ' << curve.std_deg[k] << ' '
            << curve.episodes[k] << '\n';
      if (curve.time_from_shot_s.empty()) out << "nan nan nan 0\n";  // no shot: an empty line, not a gnuplot error
      g << (i ? ", " : "") << quoted(file.string()) << " using 1:($2-$3):($2+$3) with filledcurves lc rgb '"
        << colour(i) << "' notitle, " << quoted(file.string()) << " using 1:2 with lines lw 2 " << line_style(i)
        << " title " << quoted(runs[i].name) << " noenhanced";
    }
    g << "\nunset arrow\n";
  }

  std::vector<std::string> made = {position_png, actions_png, snapshots_png, aim_png};
  if (!curves.empty()) {
    const std::string curves_png = (dir / "training_curves.png").string();
    g << "reset\nset terminal pngcairo size 1000,600 font 'Sans,11' linewidth 1.5\nset output " << quoted(curves_png)
      << "\nset datafile separator ','\nset grid lc rgb '#dddddd'\nset key bottom right box opaque\n"
      << "set xlabel 'training samples'\nset ylabel 'mean episode return (training episodes)'\n"
      << "set title \"Training: mean return per epoch. Each policy is scored on its own training task: one trained "
         "without the recoil\\nnever meets a shot, so its return is higher; compare the policies in the tables, "
         "not here.\"\nplot ";
    for (size_t i = 0; i < curves.size(); ++i)
      g << (i ? ", " : "") << quoted(curves[i].train_log_csv)
        << " using (column('samples')):(column('mean_return')) with lines lw 2 " << line_style(i) << " title "
        << quoted(curves[i].conditions.empty() ? curves[i].name : curves[i].name + " (" + curves[i].conditions + ")")
        << " noenhanced";  // plugin names have underscores, not subscripts
    g << "\n";
    made.push_back(curves_png);
  }

  run_gnuplot(data_dir / "plots.gp", g.str(), made);
  return made;
}

std::string write_pareto_plot(const std::string& out_dir, const std::string& title, const std::vector<ParetoPoint>& points) {
  const fs::path dir(out_dir);
  const fs::path data_dir = dir / "plot_data";
  fs::create_directories(data_dir);
  const std::string png = (dir / "aim_pareto.png").string();
  std::vector<std::string> names;
  for (const auto& p : points)
    if (std::find(names.begin(), names.end(), p.series) == names.end()) names.push_back(p.series);
  std::ostringstream g;
  g << "set terminal pngcairo size 900,600 font 'Sans,11' linewidth 1.5\nset output " << quoted(png) << "\n"
    << "set grid lc rgb '#dddddd'\nset key top right box opaque\nset title " << quoted(title) << " noenhanced\n"
    << "set xlabel 'aim error at the shot (deg), mean over episodes'\nset ylabel 'p_x (m), mean over episodes' noenhanced\n"
    << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\nplot ";
  for (size_t i = 0; i < names.size(); ++i) {
    const fs::path file = data_dir / ("aim_pareto_" + std::to_string(i) + ".dat");
    std::ofstream out(file);
    out << "# aim_error_deg p_x_m\n";
    for (const auto& p : points)
      if (p.series == names[i]) out << p.aim_error_deg << ' ' << p.p_x_m << '\n';
    g << (i ? ", " : "") << quoted(file.string()) << " using 1:2 with points pt 7 ps 1.5 lc rgb '" << colour(i)
      << "' title " << quoted(names[i].empty() ? "jobs" : names[i]) << " noenhanced";
  }
  g << "\n";
  run_gnuplot(data_dir / "aim_pareto.gp", g.str(), {png});
  return png;
}

std::string write_sweep_plot(const std::string& out_dir, const std::string& title, const std::string& x_label,
                             const std::vector<SweepSeries>& series) {
  const fs::path dir(out_dir);
  const fs::path data_dir = dir / "plot_data";
  fs::create_directories(data_dir);
  const std::string png = (dir / "p_norm.png").string();
  std::ostringstream g;
  g << "set terminal pngcairo size 900,550 font 'Sans,11' linewidth 1.5\nset output " << quoted(png) << "\n"
    << "set grid lc rgb '#dddddd'\nset key top left box opaque\nset logscale y\nset offsets 0.3, 0.3, 0, 0\n"
    << "set title " << quoted(title) << " noenhanced\nset xlabel " << quoted(x_label)
    << " noenhanced\nset ylabel '‖p‖ (m), mean ± std over seeds'\nset xtics (";
  // The categories of the first series name the ticks; every series is drawn at 0, 1, 2, ...
  for (size_t k = 0; !series.empty() && k < series[0].labels.size(); ++k)
    g << (k ? ", " : "") << quoted(series[0].labels[k]) << ' ' << k;
  g << ") noenhanced\nplot ";
  const std::string style = series.size() == 1 ? "yerrorbars ps 1.5" : "yerrorlines lw 2";
  for (size_t i = 0; i < series.size(); ++i) {
    const fs::path file = data_dir / ("p_norm_" + std::to_string(i) + ".dat");
    std::ofstream out(file);
    out << "# label mean_m std_m\n";
    for (size_t k = 0; k < series[i].labels.size(); ++k)
      out << '"' << series[i].labels[k] << "\" " << series[i].mean_m[k] << ' ' << series[i].std_m[k] << '\n';
    // Lines are offset sideways a little so that error bars do not hide each other.
    const double shift = 0.06 * (static_cast<double>(i) - 0.5 * static_cast<double>(series.size() - 1));
    g << (i ? ", " : "") << quoted(file.string()) << " using ($0+" << shift << "):2:3 with " << style
      << " pt 7 lc rgb '" << colour(i) << "' title " << quoted(series[i].name.empty() ? "all seeds" : series[i].name)
      << " noenhanced";
  }
  g << "\n";
  run_gnuplot(data_dir / "p_norm.gp", g.str(), {png});
  return png;
}

std::string write_heatmap_plot(const std::string& out_dir, const std::string& name, const std::string& title,
                               const std::vector<std::string>& rows, const std::vector<std::string>& columns,
                               const std::vector<std::vector<double>>& values, const std::vector<std::vector<int>>& marked) {
  const fs::path dir(out_dir);
  const fs::path data_dir = dir / "plot_data";
  fs::create_directories(data_dir);
  const std::string png = (dir / (name + ".png")).string();
  const fs::path data = data_dir / (name + ".dat");
  {
    std::ofstream out(data);
    out << "# column row value label\n";
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < columns.size(); ++c) {
        const double v = values[r][c];
        std::string label = number_text(v, NumberFormat::fixed(v < 0.9995 ? 3 : 2));  // 0.042, 1.31; never 3.4e-16
        if (marked[r][c]) label += "\\n✗ " + std::to_string(marked[r][c]);
        // The colour scale is logarithmic: a value at or below its floor is drawn at the floor.
        out << c << ' ' << r << ' ' << (std::isfinite(v) ? std::max(v, 0.01) : 100.0) << " \"" << label << "\"\n";
      }
  }
  std::ostringstream g;
  const size_t width = 260 + 110 * columns.size(), height = 140 + 34 * rows.size();
  g << "set terminal pngcairo size " << width << "," << height << " font 'Sans,10'\nset output " << quoted(png) << "\n"
    << "set title " << quoted(title) << " noenhanced\nset logscale cb\nset cbrange [0.01:10]\n"
    << "set palette defined (0 '#1a9850', 1 '#fee08b', 2 '#d73027')\nset cblabel '‖p‖ (m)'\n"
    << "set xrange [-0.5:" << columns.size() - 0.5 << "]\nset yrange [" << rows.size() - 0.5 << ":-0.5]\n"
    << "set xtics rotate by -30 left noenhanced (";
  // A tic label is a format: '%' must be doubled ("peak force +30 %").
  const auto tic = [](const std::string& label) {
    std::string out;
    for (char ch : label) out += ch == '%' ? std::string("%%") : ch == '\'' ? std::string("''") : std::string(1, ch);
    return "'" + out + "'";
  };
  for (size_t c = 0; c < columns.size(); ++c) g << (c ? ", " : "") << tic(columns[c]) << ' ' << c;
  g << ")\nset ytics noenhanced (";
  for (size_t r = 0; r < rows.size(); ++r) g << (r ? ", " : "") << tic(rows[r]) << ' ' << r;
  g << ")\nset tics scale 0\nunset key\nset lmargin at screen " << 220.0 / width << "\n"
    << "plot " << quoted(data.string()) << " using 1:2:3 with image, '' using 1:2:4 with labels font 'Sans,9' noenhanced\n";
  run_gnuplot(data_dir / (name + ".gp"), g.str(), {png});
  return png;
}

}  // namespace recoil::pipeline

namespace recoil::pipeline {

std::string write_training_plot(const std::string& out_dir, double kl_threshold, double kl_spike_factor,
                                bool quality_checks, double stop_at_p_x_m) {
  const fs::path dir(out_dir);
  const std::string log = (dir / "train_log.csv").string();
  const std::string png = (dir / "training.png").string();
  const fs::path data_dir = dir / "plot_data";
  fs::create_directories(data_dir);
  auto panel = [&](const std::string& title, const std::string& expression, const std::string& extra = "") {
    std::ostringstream p;
    p << "set title " << quoted(title) << " noenhanced\n" << extra << "plot " << quoted(log)
      << " using (column('epoch')):" << expression << " with lines lw 2 lc rgb '#1f5fa8' notitle\nunset logscale y\n";
    return p.str();
  };
  std::ostringstream g;
  g << "set terminal pngcairo size 1400," << (quality_checks ? 1350 : 1100) << " font 'Sans,10' linewidth 1.2\n"
    << "set output " << quoted(png) << "\n"
    << "set datafile separator ','\nset datafile missing 'nan'\nset grid lc rgb '#dddddd'\nset xlabel 'epoch'\n"
    << "set multiplot layout " << (quality_checks ? 5 : 4)
    << ",2 title 'Training diagnostics, from the training log (columns.md defines each column)'\n";
  // Return, with the mean-action evaluations as points when there are any.
  g << "set title 'mean return per epoch (training episodes); points: mean-action evaluation'\nset key bottom right\n"
    << "plot " << quoted(log) << " using (column('epoch')):(column('mean_return')) with lines lw 2 lc rgb '#1f5fa8' "
    << "title 'training', " << quoted(log)
    << " using (column('epoch')):(column('eval_return')) with points pt 7 ps 1 lc rgb '#c0392b' title 'evaluation'\n"
    << "unset key\n";
  g << panel("mean episode length (steps)", "(column('mean_episode_length'))");
  g << panel("policy loss", "(column('policy_loss'))");
  g << panel("value loss", "(column('value_loss'))");
  // KL on a log scale with the adaptive schedule's band and the spike level.
  g << "set title 'KL divergence per update (log); dashed: kl_threshold ×½, ×2 (the schedule moves the rate), "
       "red: × "
    << kl_spike_factor << " (a spike)' noenhanced\nset logscale y\n"
    << "plot " << quoted(log) << " using (column('epoch')):(column('kl')) with lines lw 2 lc rgb '#1f5fa8' notitle, "
    << 0.5 * kl_threshold << " with lines dt 2 lc rgb '#777777' notitle, " << 2 * kl_threshold
    << " with lines dt 2 lc rgb '#777777' notitle, " << kl_spike_factor * kl_threshold
    << " with lines lc rgb '#c0392b' notitle\nunset logscale y\n";
  g << panel("learning rate (log)", "(column('learning_rate'))", "set logscale y\n");
  g << panel("entropy of the policy (nats)", "(column('entropy'))");
  g << "set title 'time per epoch (s): simulation, network inference, PPO update'\nset key top right\n"
    << "plot " << quoted(log) << " using (column('epoch')):(column('sim_s')) with lines lw 2 lc rgb '#2e8b57' title "
    << "'simulation', " << quoted(log)
    << " using (column('epoch')):(column('inference_s')) with lines lw 2 lc rgb '#d4a017' title 'inference', "
    << quoted(log) << " using (column('epoch')):(column('update_s')) with lines lw 2 lc rgb '#c0392b' title 'update'\n";
  if (quality_checks) {
    g << "unset key\nset title 'quality check (log): mean p_x (m) of the mean action on train.quality_scenario"
      << (stop_at_p_x_m > 0 ? "; dashed: train.stop_at_p_x_m" : "") << "' noenhanced\nset logscale y\n"
      << "plot " << quoted(log)
      << " using (column('epoch')):(column('quality_p_x_m')) with linespoints pt 7 lw 2 lc rgb '#8e44ad' notitle";
    if (stop_at_p_x_m > 0) g << ", " << stop_at_p_x_m << " with lines dt 2 lc rgb '#777777' notitle";
    g << "\nunset logscale y\n";
  }
  g << "unset multiplot\n";
  run_gnuplot(data_dir / "training.gp", g.str(), {png});
  return png;
}

}  // namespace recoil::pipeline
