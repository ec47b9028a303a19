// The scenario as it flies, for the resolved files written beside results.
#pragma once

#include <toml++/toml.h>

#include "recoil/core/scenario.hpp"

namespace recoil {

// `scenario.resolved` with each plugin slot's configuration as given (the
// reader leaves a plugin's config to the plugin): every value the scenario
// flies with but the plugins' own defaults. world_of takes its world from it.
toml::table resolved_with_plugin_configs(const Scenario& scenario);

}  // namespace recoil
