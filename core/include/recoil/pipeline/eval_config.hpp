// What an evaluation flies, typed: the policies (from the scenario's
// [eval] section, or from `recoil eval --policy / --policy-set / --train-log`)
// and the episode count. Read like TrainConfig: unknown keys, wrong types and
// out-of-range values are errors with file:line.
//
//   [eval]
//   episodes = 8
//   [[eval.policy]]            # one per policy, in table order
//   name = "Nominal"
//   file = "policies/nominal.pt"        # relative to the scenario, or "plugin:<name>[,key=value]" or a .so
//   train_log = "policies/nominal.csv"  # optional: a train_log.csv for the training-curve figure
//   set = ["observation.history_steps=10"]  # optional: this policy's own settings
//   robustness_suite = "robustness.toml"    # optional, in [eval]: the suite flown after the evaluation
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/policy_world.hpp"

namespace recoil::pipeline {

// One scenario key set to one value, typed as TOML types it ("10" an
// integer, "0.5" a float, a bare word a string). `given` is the text as the
// user wrote it, for the report and the command line.
struct Setting {
  using Value = std::variant<bool, int64_t, double, std::string, toml::array>;
  std::string key;  // dotted: "observation.history_steps"
  Value value;
  std::string given;  // "observation.history_steps=10"
  // Where it came from, for messages: "--set", "--policy-set IT",
  // "--policy IT=plugin:x,...", "file.toml:12".
  std::string origin = "--set";
};
// "dotted.key=value" → Setting, read as `--set` reads it. Throws
// std::invalid_argument naming `what` ("--set", "--policy-set IT"), which
// also becomes the setting's origin.
Setting parse_setting(const std::string& key_value, const std::string& what);
// Sets the key in the document, creating tables on the way; throws
// std::invalid_argument if a part of the path is not a table.
void apply_setting(toml::table& document, const Setting& setting);

enum class PolicySource {
  policy_file,    // a policy.pt, flown by the mlp plugin
  plugin,         // a policy plugin by name, with its config keys
  shared_object,  // a policy plugin's .so by path
};

struct PolicyChoice {
  std::string name;  // labels the tables
  PolicySource source = PolicySource::policy_file;
  std::string path;                    // absolute policy.pt or .so; the plugin's name
  std::vector<Setting> plugin_config;  // plugin:<name>,key=value → policy.config.key
  std::vector<Setting> settings;       // the policy's own (history, trigger, ...) on the shared scenario
  std::string train_log;               // "" or a train_log.csv, for the training-curve figure
  std::string given;                   // what followed NAME= as given, for the command line
  // What its policy.pt records of its training (attach_policy_records); null
  // for a plugin, or before it is attached. Flown by default with the action
  // scaling and history it records; its own settings win.
  std::shared_ptr<const PolicyRecord> record;
  // The policy.pt it flies, "" for a plugin.
  std::string policy_file() const { return source == PolicySource::policy_file ? path : ""; }
};

// "NAME=path/policy.pt", "NAME=plugin:<name>[,key=value...]", "NAME=path.so" or
// "NAME=path/policy.toml" (a file holding only [policy] plugin = "<name>" and
// its [policy.config] keys: a tuned classical controller, scenarios/policies/).
PolicyChoice parse_policy_choice(const std::string& text);
// Adds a setting of the policy's own. A key that decides the episodes
// (scenario.*, initial.*, shot.*, disturbance.*, timing.*, reward.*,
// airframe.*) is refused: the policies would no longer meet the same episodes.
// `origin` names where it was given ("file.toml:12"; "": "--policy-set NAME").
void add_policy_setting(PolicyChoice& policy, const std::string& key_value, const std::string& origin = "");
// `--policy-set NAME:key=value`: the setting goes to the policy of that name.
void add_policy_setting(std::vector<PolicyChoice>& policies, const std::string& name_key_value);
// `--train-log NAME=path`: the training curve of the policy of that name.
void add_train_log(std::vector<PolicyChoice>& policies, const std::string& name_path);

// Reads each policy file's record once (one read for a file named twice) and
// attaches it to every choice flying that file. Throws what `read` throws.
void attach_policy_records(std::vector<PolicyChoice>& policies, const PolicyRecordReader& read);

struct EvalConfig {
  uint32_t episodes = 8;
  std::vector<PolicyChoice> policies;
  // "" or a robustness suite file (eval.robustness_suite, `recoil eval --suite`):
  // every policy also flies each of its conditions (pipeline/robustness.hpp).
  std::string robustness_suite;
};

// The [eval] section of a scenario (paths relative to the scenario's folder);
// ScenarioError with every problem, each "file:line: eval.key: ...".
// `require_policies`: an [eval] without a policy is an error (`recoil run`).
EvalConfig read_eval_config(const Scenario& scenario, bool require_policies = true);

// Before any work: names unique, each train log a readable train_log.csv.
// Throws std::invalid_argument.
void check_eval_config(const EvalConfig& config);

}  // namespace recoil::pipeline
