#include "recoil/pipeline/validation.hpp"

#include <algorithm>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/px4/sitl_model.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/robustness.hpp"
#include "recoil/pipeline/sweep.hpp"

namespace recoil::pipeline {

void check_scenario_plugins(const Scenario& scenario) {
  PluginRegistry registry(scenario.plugin_search_path);
  Diagnostics diagnostics;
  auto resolved = resolve_plugins(scenario, registry, /*with_policy=*/true, diagnostics);
  diagnostics.throw_if_any();
  const recoil_setup setup = make_setup(scenario);
  size_t disturbance = 0;
  for (auto& [kind, plugin] : resolved) {
    // Of stacked disturbances, say which entry refused its settings.
    const bool stacked = kind == RECOIL_KIND_DISTURBANCE && scenario.disturbances.size() > 1;
    const std::string entry = stacked ? scenario.disturbances[disturbance].slot + ": " : "";
    if (kind == RECOIL_KIND_DISTURBANCE) ++disturbance;
    try {
      PluginInstance instance(plugin.library, plugin.config, setup);
    } catch (const PluginError& e) {
      diagnostics.error(scenario.file + ": " + entry + e.what());
    }
  }
  diagnostics.throw_if_any();
}

namespace {

// A sweep file: a [sweep] table and no [scenario] (a scenario with a [sweep]
// table is a scenario with an unknown key, and its reader says so).
bool is_sweep_document(const std::string& text, const std::string& file) {
  try {
    const toml::table document = toml::parse(text, file);
    return document.contains("sweep") && !document.contains("scenario");
  } catch (const toml::parse_error&) {
    return false;  // the scenario reader says what is wrong with it
  }
}

// A robustness suite file: [[condition]] tables and no [scenario].
bool is_suite_document(const std::string& text, const std::string& file) {
  try {
    const toml::table document = toml::parse(text, file);
    return document.contains("condition") && !document.contains("scenario");
  } catch (const toml::parse_error&) {
    return false;
  }
}

}  // namespace

std::string validate_file(const std::string& file, const std::vector<std::string>& overrides,
                          const TrainSectionCheck& check_train,
                          const std::function<void(const std::vector<std::string>&)>& warn) {
  std::string text;
  try {
    text = read_input_file(file, "scenario file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
  if (overrides.empty() && is_sweep_document(text, file)) {
    const SweepConfig sweep = parse_sweep(text, file);
    check_sweep_jobs(sweep, check_train);
    return "ok (sweep '" + sweep.name + "', " + std::to_string(expand_sweep(sweep).size()) + " jobs, evaluated on " +
           sweep.eval_scenario + ")";
  }
  if (overrides.empty() && is_suite_document(text, file)) {
    const RobustnessSuite suite = parse_robustness_suite(text, file);
    check_robustness_suite_keys(suite);
    const size_t n = suite.conditions.size();
    return "ok (robustness suite '" + suite.name + "', " + std::to_string(n) + (n == 1 ? " condition, " : " conditions, ") +
           std::to_string(suite.episodes) + " episodes each; settings checked against the built-in defaults, and "
           "against a scenario when one names the suite in eval.robustness_suite)";
  }
  const Scenario scenario = parse_scenario(text, file, overrides);
  if (warn) warn(scenario.warnings);
  check_scenario_plugins(scenario);
  // [eval] and [train] are read as `recoil run` and `recoil train` read them,
  // with the robustness suite [eval] names checked against this scenario.
  std::string suite_note;
  if (scenario.document.contains("eval")) {
    const EvalConfig config = read_eval_config(scenario);
    if (!config.robustness_suite.empty()) {
      const RobustnessSuite suite = load_robustness_suite(config.robustness_suite);
      check_robustness_suite(ScenarioSource(file, overrides), suite);
      suite_note = ", " + std::to_string(config.policies.size()) + " [[eval.policy]], robustness suite '" + suite.name +
                   "' (" + std::to_string(suite.conditions.size()) + " conditions) checked against it";
    }
  }
  if (check_train && scenario.document.contains("train")) check_train(scenario);
  if (scenario.document.contains("sitl")) (void)px4::read_sitl_config(scenario);  // as `recoil sitl` reads it
  return "ok (scenario '" + scenario.name + "', " + std::to_string(scenario.num_envs) + " environments, disturbance '" +
         scenario.disturbance_names() + "', trigger '" + scenario.trigger.name_or_path + "', controller '" +
         scenario.controller.name_or_path + "', policy '" + scenario.policy.name_or_path + "'" + suite_note + ")";
}

}  // namespace recoil::pipeline
