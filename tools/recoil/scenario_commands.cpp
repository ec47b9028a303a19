// validate, plugins, rollout.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/core/rollout.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/train_config.hpp"
#endif

namespace recoil::cli {

void print_error(const std::string& command, const std::string& message) {
  // One line per problem, as compilers do, so editors can jump to file:line.
  size_t start = 0;
  while (start < message.size()) {
    const size_t end = std::min(message.find('\n', start), message.size());
    std::fprintf(stderr, "recoil %s: error: %s\n", command.c_str(), message.substr(start, end - start).c_str());
    start = end + 1;
  }
}

void print_warnings(const std::string& command, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "recoil %s: warning: %s\n", command.c_str(), w.c_str());
}

namespace {

// Loads the scenario and checks every plugin and its configuration, creating
// each once so that plugin-side checks run too.
void check_scenario_plugins(const Scenario& scenario, PluginRegistry& registry) {
  Diagnostics diagnostics;
  std::vector<ResolvedPlugin> resolved;
  for (auto kind : {RECOIL_KIND_DISTURBANCE, RECOIL_KIND_TRIGGER, RECOIL_KIND_CONTROLLER, RECOIL_KIND_POLICY})
    resolved.push_back(resolve_plugin(scenario, registry, kind, diagnostics));
  diagnostics.throw_if_any();
  const recoil_setup setup = make_setup(scenario);
  for (auto& plugin : resolved) {
    try {
      PluginInstance instance(plugin.library, plugin.config, setup);
    } catch (const PluginError& e) {
      diagnostics.error(scenario.file + ": " + e.what());
    }
  }
  diagnostics.throw_if_any();
}

std::string value_text(const recoil_config_key& key) {
  char buffer[64];
  switch (key.type) {
    case RECOIL_VALUE_STRING: return std::string("\"") + (key.default_text ? key.default_text : "") + "\"";
    case RECOIL_VALUE_BOOLEAN: return key.default_number != 0 ? "true" : "false";
    case RECOIL_VALUE_INTEGER: std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(key.default_number)); return buffer;
    default: std::snprintf(buffer, sizeof buffer, "%g", key.default_number); return buffer;
  }
}

std::string range_text(const recoil_config_key& key) {
  if (key.type != RECOIL_VALUE_NUMBER && key.type != RECOIL_VALUE_INTEGER) return "";
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, " in [%g, %g]", key.min_value, key.max_value);
  return buffer;
}

}  // namespace

int validate(const ScenarioArgs& args) {
  try {
    const Scenario scenario = load_scenario(args.file, args.overrides);
    print_warnings("validate", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    check_scenario_plugins(scenario, registry);
#ifdef RECOIL_WITH_TORCH
    // [train] is read as `recoil train` reads it: a key train would refuse fails here.
    if (scenario.document.contains("train")) learning::read_train_config(scenario);
#endif
    std::printf("%s: ok (scenario '%s', %u environments, disturbance '%s', trigger '%s', controller '%s', policy '%s')\n",
                args.file.c_str(), scenario.name.c_str(), scenario.num_envs, scenario.disturbance.name_or_path.c_str(),
                scenario.trigger.name_or_path.c_str(), scenario.controller.name_or_path.c_str(),
                scenario.policy.name_or_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("validate", e.what());
    return 1;
  }
}

int list_plugins(const std::vector<std::string>& extra_dirs) {
  PluginRegistry registry(extra_dirs);
  const auto listings = registry.scan();
  std::printf("search path:");
  for (const auto& dir : registry.search_path()) std::printf(" %s", dir.c_str());
  std::printf("\n");
  int found = 0;
  for (const auto& listing : listings) {
    if (!listing.library) continue;
    const recoil_plugin& d = listing.library->descriptor();
    ++found;
    std::printf("\n%-12s %-16s ABI %u  version %s\n  %s\n  file: %s\n", kind_name(d.kind), d.name, d.abi_version,
                d.version ? d.version : "?", d.summary ? d.summary : "", listing.path.c_str());
    if (d.kind == RECOIL_KIND_POLICY && (d.flags & RECOIL_FLAG_PRIVILEGED))
      std::printf("  privileged: reads the true shot time and force\n");
    for (uint32_t i = 0; i < d.config_key_count; ++i) {
      const recoil_config_key& key = d.config_keys[i];
      std::printf("    %-22s = %-12s%s  %s\n", key.name, value_text(key).c_str(), range_text(key).c_str(),
                  key.doc ? key.doc : "");
    }
  }
  for (const auto& listing : listings)
    if (!listing.library) std::printf("\nskipped %s\n", listing.problem.c_str());
  std::printf("\n%d plugins\n", found);
  return found > 0 ? 0 : 1;
}

int rollout(const ScenarioArgs& args, const std::string& out_dir, bool mcap) {
  try {
    const Scenario scenario = load_scenario(args.file, args.overrides);
    print_warnings("rollout", scenario.warnings);
    PluginRegistry registry(scenario.plugin_search_path);
    const RolloutResult result = run_rollout(scenario, registry, out_dir, {.replay_page = true, .mcap = mcap});
    if (!result.replay_note.empty()) std::fprintf(stderr, "recoil rollout: note: %s\n", result.replay_note.c_str());
    double mean_return = 0;
    for (const auto& episode : result.episodes) mean_return += episode.return_sum / result.episodes.size();
    std::printf("%s: %zu episodes, %llu steps, mean return %.2f -> %s/timeseries.csv\n", args.file.c_str(),
                result.episodes.size(), static_cast<unsigned long long>(result.steps), mean_return, out_dir.c_str());
    for (const auto& d : result.diverged)
      std::fprintf(stderr, "recoil rollout: env %u episode %u diverged at t = %.2f s (%s)\n", d.env, d.episode,
                   d.time_s, d.detail.c_str());
    if (!result.diverged.empty()) {
      std::fprintf(stderr, "recoil rollout: %zu episodes diverged; the trajectories are kept for inspection\n",
                   result.diverged.size());
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("rollout", e.what());
    return 1;
  }
}

int replay(const std::string& run_dir, const std::string& out_file, bool mcap) {
  try {
    const ReplayData data = read_run_folder(run_dir);
    const std::string page = out_file.empty() ? run_dir + "/replay.html" : out_file;
    OutputFile file(page);
    file.stream() << replay_page(data);
    std::unique_ptr<OutputFile> recording;
    if (mcap) {
      recording = std::make_unique<OutputFile>((std::filesystem::path(page).parent_path() / "episodes.mcap").string());
      write_episodes_mcap(data, recording->stream());
    }
    file.commit();
    if (recording) recording->commit();
    const std::string note = replay_decimation_note(data);
    if (!note.empty()) std::fprintf(stderr, "recoil replay: note: %s\n", note.c_str());
    std::printf("%s: %zu policies, %zu episodes -> %s%s\n", run_dir.c_str(), data.policies.size(), data.episodes.size(),
                page.c_str(), mcap ? " and episodes.mcap" : "");
    return 0;
  } catch (const std::exception& e) {
    print_error("replay", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
