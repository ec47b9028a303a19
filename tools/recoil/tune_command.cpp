// `recoil tune`: Nelder–Mead over a policy plugin's config keys, every
// candidate flown by the evaluation protocol (recoil/core/tuning.hpp); prints
// one line per candidate and writes the search's log and the best candidate.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/tuning.hpp"

namespace recoil::cli {

int tune(const TuneArgs& args) {
  try {
    TuneOptions options;
    options.scenario_file = args.scenario.file;
    options.overrides = args.scenario.overrides;
    options.plugin = args.plugin;
    options.fixed = args.fixed;
    for (const auto& p : args.parameters) options.parameters.push_back(parse_tune_parameter(p));
    options.objective = args.objective;
    options.episodes = args.episodes;
    options.max_evaluations = args.evaluations;
    if (args.max_aim_error_deg > 0) options.max_aim_error_deg = args.max_aim_error_deg;
    options.aim_constraint = args.aim_constraint;
    check_tune_options(options);
    if (args.log.empty()) throw std::invalid_argument("--log: a file for the search's log is required");

    OutputFile log(args.log);
    log.stream() << "evaluation";
    for (const auto& p : options.parameters) log.stream() << ',' << p.key;
    log.stream() << ",objective,p_x_m,p_norm_m,mean_aim_error_deg,max_aim_error_deg,max_abs_elevation_deg,mean_pitch_at_shot_deg,lost,refused\n";
    std::fprintf(stderr, "recoil tune: %s on %s, %u episodes, objective %s%s, at most %d evaluations\n",
                 options.plugin.c_str(), options.scenario_file.c_str(), options.episodes, options.objective.c_str(),
                 std::isfinite(options.max_aim_error_deg)
                     ? (", " + options.aim_constraint + " ≤ " + std::to_string(options.max_aim_error_deg) +
                        " deg at the shot in every episode").c_str()
                     : "",
                 options.max_evaluations);
    const TuneResult result = tune(options, [&](const TuneEvaluation& e) {
      std::string row = std::to_string(e.index);
      for (double v : e.values) {
        row += ',';
        append_number(row, v);
      }
      for (double v : {e.objective, e.p_x, e.p_norm, e.mean_aim_error_deg, e.max_aim_error_deg, e.max_abs_elevation_deg,
                       e.mean_pitch_at_shot_deg}) {
        row += ',';
        append_number(row, v);
      }
      row += ',';
      row += std::to_string(e.lost);
      row += ',';
      if (!e.refused.empty()) {
        row += '"';
        row += e.refused;
        row += '"';
      }
      row += '\n';
      log.stream() << row;
      if (!e.refused.empty()) {
        std::fprintf(stderr, "  %3d  refused: %s\n", e.index, e.refused.c_str());
        return;
      }
      std::fprintf(stderr, "  %3d  objective %.4f  p_x %.4f  ‖p‖ %.4f  aim error max %.2f, |elevation| max %.2f deg  lost %d  %s\n",
                   e.index, e.objective, e.p_x, e.p_norm, e.max_aim_error_deg, e.max_abs_elevation_deg, e.lost,
                   tune_policy_spec(options, e.values).c_str());
    });
    log.commit();
    const TuneEvaluation& best = result.best;
    std::printf("best of %zu: objective %.4f, p_x %.4f m, ‖p‖ %.4f m, aim error mean %.2f max %.2f deg, lost %d\n",
                result.evaluations.size(), best.objective, best.p_x, best.p_norm, best.mean_aim_error_deg,
                best.max_aim_error_deg, best.lost);
    std::printf("%s\n", tune_policy_spec(options, best.values).c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("tune", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
