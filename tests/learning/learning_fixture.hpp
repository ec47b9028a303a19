// Small training scenarios for the learning tests, and a scratch folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"

#ifndef RECOIL_PLUGIN_DIR
#error "RECOIL_PLUGIN_DIR must name the folder of the built plugin libraries"
#endif

namespace recoil::test {

// Hover with randomised initial states, no shot unless `disturbance` says so.
inline std::string learning_scenario_text(uint32_t envs, uint32_t episode_steps, const std::string& disturbance = "none",
                                          const std::string& trigger = "none") {
  return "[scenario]\nname = \"learning_test\"\nseed = 3\nthreads = 2\nenvs = " + std::to_string(envs) +
         "\n[timing]\nepisode_steps = " + std::to_string(episode_steps) +
         "\n[initial]\nposition_m = [0.8, 0.8, 0.8]\nvelocity_m_s = [0.5, 0.5, 0.5]\nattitude_rad = [0.2, 0.2, 0.2]\n"
         "[shot]\nfire_time_min_s = 0.2\nfire_time_max_s = 0.5\n"
         "[disturbance]\nplugin = \"" + disturbance + "\"\n[trigger]\nplugin = \"" + trigger +
         "\"\n[policy]\nplugin = \"position_hold\"\n";
}

inline Scenario learning_scenario(const std::string& text, const std::vector<std::string>& overrides,
                                  const std::string& folder) {
  return parse_scenario(text, folder + "/scenario_under_test.toml", overrides);
}

inline PluginRegistry test_registry() { return PluginRegistry({RECOIL_PLUGIN_DIR}); }

// A fresh folder per test under the system temp dir.
inline std::string scratch_folder(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "recoil_learning_tests" /
                                    (std::string(info->test_suite_name()) + "." + info->name()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace recoil::test
