// `recoil run [scenarios/paper.toml]`: the main job. Evaluates the policies
// the scenario's [eval] section names (the three shipped ones for the paper
// scenario) under the paper's protocol into a fresh folder under runs/.
//
//   [eval]
//   episodes = 8
//   [[eval.policy]]            # one per policy, in table order
//   name = "Nominal"
//   file = "policies/nominal.pt"        # relative to the scenario, or "plugin:<name>[,key=value]"
//   train_log = "policies/nominal.csv"  # optional: a train_log.csv for the training-curve figure
//   set = ["observation.history_steps=10"]  # optional: this policy's own settings
#include <ctime>
#include <filesystem>

#include "commands.hpp"
#include "recoil/core/evaluation.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil::cli {

namespace {

namespace fs = std::filesystem;

// One [[eval.policy]] entry: name, file (or "plugin:<name>[,key=value]"),
// optional train_log; paths relative to the scenario's folder.
void read_policy_entry(const toml::table* entry, const std::string& where, const Scenario& scenario,
                       Diagnostics& diagnostics, EvalArgs& eval_args) {
  toml::table resolved;
  TableReader reader(entry, where, scenario.file, diagnostics, resolved);
  const std::string name = reader.text("name", "");
  std::string file = reader.text("file", "");
  std::string train_log = reader.text("train_log", "");
  const std::vector<std::string> own = reader.text_list("set");
  reader.finish();
  if (name.empty() || file.empty()) {
    diagnostics.error(reader.location("name") + ": every [[eval.policy]] needs a name and a file");
    return;
  }
  auto near_scenario = [&](const std::string& path) {
    return fs::path(path).is_relative() ? (fs::path(scenario.base_dir) / path).lexically_normal().string() : path;
  };
  if (file.rfind("plugin:", 0) != 0) {
    file = near_scenario(file);
    if (!fs::exists(file)) diagnostics.error(reader.location("file") + ": " + name + ": no file " + file);
  }
  eval_args.policies.push_back(name + "=" + file);
  PolicySpec check{name, {}, "", {}};
  for (const auto& key_value : own) {
    try {
      add_policy_override(check, key_value);
      eval_args.policy_sets.push_back(name + ":" + key_value);
    } catch (const std::invalid_argument& e) {
      diagnostics.error(reader.location("set") + ": " + e.what());
    }
  }
  if (!train_log.empty()) {
    train_log = near_scenario(train_log);
    if (!fs::exists(train_log)) diagnostics.error(reader.location("train_log") + ": no file " + train_log);
    eval_args.train_logs.push_back(name + "=" + train_log);
  }
}

}  // namespace

int run(const ScenarioArgs& args, const std::string& out_dir, bool mcap) {
  try {
    const Scenario scenario = load_scenario(args.file, args.overrides);
    Diagnostics diagnostics;
    toml::table resolved;
    const toml::table* section = scenario.document["eval"].as_table();
    TableReader reader(section, "eval", scenario.file, diagnostics, resolved);
    EvalArgs eval_args;
    eval_args.scenario = args;
    eval_args.episodes = static_cast<unsigned>(reader.integer("episodes", 8, Range::between(1, 10000)));
    reader.accept("policy");
    reader.finish();
    if (const toml::array* entries = section ? section->get_as<toml::array>("policy") : nullptr) {
      for (size_t i = 0; i < entries->size(); ++i)
        read_policy_entry((*entries)[i].as_table(), "eval.policy[" + std::to_string(i) + "]", scenario, diagnostics,
                          eval_args);
    }
    if (eval_args.policies.empty())
      diagnostics.error(scenario.file + ": eval.policy: names no policy; `recoil run` evaluates the [[eval.policy]] entries");
    diagnostics.throw_if_any();
    eval_args.out_dir = out_dir;
    eval_args.mcap = mcap;
    eval_args.invoked_as = "recoil run " + args.file;
    for (const auto& o : args.overrides) eval_args.invoked_as += " --set " + o;
    if (eval_args.out_dir.empty()) {
      // A fresh folder per run, named for the scenario and the time.
      const std::time_t now = std::time(nullptr);
      char stamp[32];
      std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
      eval_args.out_dir = "runs/" + scenario.name + "-" + stamp;
    }
    return eval(eval_args);
  } catch (const std::exception& e) {
    print_error("run", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
