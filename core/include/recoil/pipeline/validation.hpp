// What `recoil validate FILE` checks, before any work is spent on it:
// - a scenario: every key, every plugin it names (each created once, so that
//   plugin-side checks run), its [eval] section as `recoil run` reads it and
//   its [train] section as `recoil train` reads it;
// - a sweep file (one with a [sweep] table): every [sweep] key and axis, and
//   the scenarios it names, each with every job's settings, as the jobs will
//   read them.
// Errors are ScenarioError (each "file:line: key: message").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"

namespace recoil::pipeline {

// Reads [train] as `recoil train` does (a libtorch build's learning library);
// empty: [train] is not checked.
using TrainSectionCheck = std::function<void(const Scenario&)>;

// Returns "ok (scenario 'x', 16 environments, ...)" or "ok (sweep 'y', 36 jobs, ...)";
// `warn` gets the scenario's warnings ("file:line: key: ...") before the plugins are checked.
std::string validate_file(const std::string& file, const std::vector<std::string>& overrides,
                          const TrainSectionCheck& check_train,
                          const std::function<void(const std::vector<std::string>&)>& warn);

// Creates each plugin of the scenario once with its configuration.
void check_scenario_plugins(const Scenario& scenario);

}  // namespace recoil::pipeline
