// The robustness suite: every policy flies every named condition (a set of
// scenario overrides: a false alarm, a longer shot, a heavier airframe, wind)
// on the same episodes, and the results are one table and one heat map.
//
//   [suite]
//   name = "robustness"
//   episodes = 32          # per condition and policy
//   seed = 777             # scenario.seed of every condition: not a training seed
//   [[suite.policy]]       # flown besides the scenario's [eval] policies (optional)
//   name = "position_hold"
//   file = "plugin:position_hold"   # as eval.policy.file; paths relative to this file
//   [[condition]]
//   name = "false alarm"
//   set = ["shot.false_alarm_probability=1"]   # scenario keys, as --set
//   [[condition]]
//   name = "peak force +30 %"
//   force_scale = 1.3      # relative to the scenario's world (docs/scenarios.md):
//                          # every cannon config key ending in _n × 1.3;
//                          # duration_scale: keys duration…_s; mass_scale: variation.mass_scale
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/evaluation_summary.hpp"

namespace recoil::pipeline {

struct RobustnessCondition {
  std::string name;
  std::vector<std::string> settings;  // "key=value", as --set, as written (the report's table)
  std::vector<ScenarioPatch> patches;  // the same, typed once when the file is read
  // Relative to the scenario's world (1 = as it is): every disturbance config
  // value whose key ends in _n (a force, N) × force_scale; every one whose
  // key starts with "duration" and ends in _s × duration_scale; the real
  // airframe's mass (variation.mass_scale) × mass_scale.
  double force_scale = 1, duration_scale = 1, mass_scale = 1;
  std::string location;  // "file:line" of the entry, for messages
};

// A condition's scales as patches on `world` (the scenario the condition
// starts from): the values it states, multiplied. ScenarioError when a scale
// has nothing to scale (a cannon that states no force).
std::vector<ScenarioPatch> condition_scale_patches(const Scenario& world, const RobustnessCondition& condition);

struct RobustnessSuite {
  std::string file, name = "robustness";
  uint32_t episodes = 32;
  uint64_t seed = 777;
  std::vector<PolicyChoice> policies;  // [[suite.policy]]
  std::vector<std::string> policy_locations;  // "file:line: suite.policy[i].name" of each
  std::vector<RobustnessCondition> conditions;
};

// Reads a suite file; ScenarioError with every problem, each "file:line: key: ...".
RobustnessSuite load_robustness_suite(const std::string& file);
RobustnessSuite parse_robustness_suite(const std::string& text, const std::string& file);

// The scenario of one condition: the source's file and overrides, then
// scenario.seed = suite.seed, then the condition's settings. A bad setting is
// a ScenarioError at the condition's file:line.
ScenarioSource condition_source(const ScenarioSource& base, const RobustnessSuite& suite,
                                const RobustnessCondition& condition);
// Every condition's settings against the built-in defaults (a suite checked
// on its own, by `recoil validate`): misspelt keys, values out of range.
void check_robustness_suite_keys(const RobustnessSuite& suite);
// Every condition resolved against the scenario, before any work: all
// problems in one ScenarioError.
void check_robustness_suite(const ScenarioSource& base, const RobustnessSuite& suite);

struct RobustnessCell {
  std::string policy, condition;
  PolicySummary summary;
};

struct RobustnessResult {
  std::vector<std::string> policies, conditions;  // in order: the table's columns and rows
  std::vector<RobustnessCell> cells;              // condition-major
  double max_error_m = 20;                        // "lost": left this sphere (reward.max_error_m)
  std::vector<toml::table> condition_scenarios;   // per condition: the scenario flown, every value resolved
  const RobustnessCell& cell(size_t condition, size_t policy) const { return cells[condition * policies.size() + policy]; }
};

// `evaluated`, then the suite's own policies but those `evaluated` flies
// already (same name, file and settings). A name used twice for different
// policies stays in, for check_eval_config to report.
std::vector<PolicyChoice> robustness_policies(const std::vector<PolicyChoice>& evaluated, const RobustnessSuite& suite);
// One line per suite policy robustness_policies leaves out, for the command
// to print: "suite.toml:9: suite.policy[0].name: 'position_hold' is flown once: ...".
std::vector<std::string> robustness_policy_notes(const std::vector<PolicyChoice>& evaluated, const RobustnessSuite& suite);

// Flies robustness_policies(policies, suite) on every condition. `progress` gets
// one line per condition. Plugins from `registry`, or the scenario's search path.
RobustnessResult run_robustness(const ScenarioSource& base, const std::vector<PolicyChoice>& policies,
                                const RobustnessSuite& suite, const std::function<void(const std::string&)>& progress,
                                PluginRegistry* registry = nullptr);

// OUT/robustness.csv (one row per policy and condition), OUT/robustness.md
// (‖p‖ per condition and policy, lost episodes marked, the conditions'
// settings) and, with `figure`, OUT/robustness.png (the heat map). Returns the files.
std::vector<std::string> write_robustness(const std::string& out_dir, const RobustnessResult& result,
                                          const RobustnessSuite& suite, const std::string& command, bool figure = true);

// The markdown table of robustness.md: a row per condition, a column per policy.
std::string robustness_table(const RobustnessResult& result);

}  // namespace recoil::pipeline
