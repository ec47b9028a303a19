#include "recoil/learning/curriculum.hpp"

#include <algorithm>
#include <string>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil::learning {

std::vector<CurriculumStage> read_curriculum(TableReader& train, uint32_t epochs, Diagnostics& diagnostics) {
  std::vector<CurriculumStage> stages;
  const toml::node* node = train.take("curriculum");
  if (!node) return stages;
  const std::string where = train.location("curriculum");
  const toml::array* array = node->as_array();
  if (!array || !array->is_array_of_tables()) {
    diagnostics.error(where + ": expected [[train.curriculum]] tables (from_epoch = N, set = [\"key=value\", ...])");
    return stages;
  }
  toml::array resolved;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::table& table = *(*array)[i].as_table();
    const std::string name = where + "[" + std::to_string(i) + "]";
    CurriculumStage stage;
    bool ok = true;
    for (const auto& [key, value] : table) {
      if (key.str() == "from_epoch") {
        const auto* integer = value.as_integer();
        if (!integer || integer->get() < 1 || integer->get() >= static_cast<int64_t>(epochs)) {
          diagnostics.error(name + ".from_epoch: expected an integer in [1, train.epochs - 1] (" +
                            std::to_string(epochs - 1) + ")");
          ok = false;
        } else {
          stage.from_epoch = static_cast<uint32_t>(integer->get());
        }
      } else if (key.str() == "set") {
        const auto* list = value.as_array();
        const bool strings = list && std::all_of(list->begin(), list->end(), [](const toml::node& n) {
                               return n.is_string() && n.as_string()->get().find('=') != std::string::npos;
                             });
        if (!strings) {
          diagnostics.error(name + ".set: expected a list of \"dotted.key=value\" strings");
          ok = false;
        } else {
          for (const toml::node& n : *list) {
            const std::string& entry = n.as_string()->get();
            if (entry.rfind("train.", 0) == 0 || entry.rfind("scenario.", 0) == 0) {
              // The trainer reads [train] and [scenario] once, at the start.
              diagnostics.error(name + ".set: " + entry + ": a stage sets the episodes, not [train] or [scenario]");
              ok = false;
            }
            stage.set.push_back(entry);
          }
        }
      } else {
        diagnostics.error(name + "." + std::string(key.str()) + ": unknown key (a stage has from_epoch and set)");
        ok = false;
      }
    }
    if (!table.contains("from_epoch")) {
      diagnostics.error(name + ": from_epoch is missing");
      ok = false;
    }
    if (ok && !stages.empty() && stage.from_epoch <= stages.back().from_epoch) {
      diagnostics.error(name + ".from_epoch: " + std::to_string(stage.from_epoch) +
                        " must be after the stage before's " + std::to_string(stages.back().from_epoch));
      ok = false;
    }
    if (!ok) continue;
    toml::array set;
    for (const std::string& s : stage.set) set.push_back(s);
    resolved.push_back(toml::table{{"from_epoch", static_cast<int64_t>(stage.from_epoch)}, {"set", std::move(set)}});
    stages.push_back(std::move(stage));
  }
  train.resolve("curriculum", std::move(resolved));
  return stages;
}

size_t curriculum_stages_at(const std::vector<CurriculumStage>& stages, uint32_t epoch) {
  size_t n = 0;
  while (n < stages.size() && stages[n].from_epoch <= epoch) ++n;
  return n;
}

bool curriculum_starts_after(const std::vector<CurriculumStage>& stages, uint32_t epoch) {
  return std::any_of(stages.begin(), stages.end(), [epoch](const CurriculumStage& s) { return s.from_epoch == epoch; });
}

std::vector<Scenario> curriculum_scenarios(const Scenario& base, const std::vector<CurriculumStage>& stages) {
  std::vector<Scenario> scenarios{base};
  std::vector<std::string> overrides;
  for (size_t k = 0; k < stages.size(); ++k) {
    const std::string name = base.file + ": train.curriculum[" + std::to_string(k) + "]";
    overrides.insert(overrides.end(), stages[k].set.begin(), stages[k].set.end());
    Scenario stage;
    try {
      stage = read_scenario_document(base.document, base.file, overrides);
      if (stage.world_alone.empty()) stage.world_alone = base.world_alone;  // the document holds the widening already
    } catch (const ScenarioError& e) {
      std::vector<std::string> messages;
      for (const std::string& m : e.messages()) messages.push_back(name + ": " + m);
      throw ScenarioError(messages);
    }
    std::vector<std::string> changed;
    if (stage.observation_size() != base.observation_size()) changed.push_back("observation.history_steps");
    if (stage.trigger.name_or_path != base.trigger.name_or_path) changed.push_back("trigger.plugin");
    if (stage.action.max_collective_thrust_n != base.action.max_collective_thrust_n)
      changed.push_back("action.max_collective_thrust_n");
    if (stage.action.max_body_rate_rad_s != base.action.max_body_rate_rad_s)
      changed.push_back("action.max_body_rate_rad_s");
    if (stage.timing.policy_dt_s != base.timing.policy_dt_s) changed.push_back("timing.policy_dt_s");
    if (stage.timing.episode_steps != base.timing.episode_steps) changed.push_back("timing.episode_steps");
    if (stage.num_envs != base.num_envs) changed.push_back("scenario.envs");
    if (!changed.empty()) {
      std::string joined;
      for (const std::string& c : changed) joined += (joined.empty() ? "" : ", ") + c;
      throw ScenarioError({name + ": a stage may not change what the policy reads or commands (" + joined + ")"});
    }
    scenarios.push_back(std::move(stage));
  }
  return scenarios;
}

}  // namespace recoil::learning
