// Small training scenarios for the learning tests, and a scratch folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/learning/trainer.hpp"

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

// A small training's settings (16 hidden units, two threads, no checkpoint
// before epoch 1000), then `more`.
inline std::vector<std::string> small_training(std::vector<std::string> more) {
  more.insert(more.begin(), {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.threads=2",
                             "train.checkpoint_every=1000"});
  return more;
}

// Every message of the ScenarioError f() throws, one a line; "accepted" when
// it throws none.
template <class F>
std::string scenario_error_messages(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    std::string text;
    for (const auto& m : e.messages()) text += m + "\n";
    return text;
  }
  return "accepted";
}

// A fresh folder per test under the system temp dir.
inline std::string scratch_folder(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "recoil_learning_tests" /
                                    (std::string(info->test_suite_name()) + "." + info->name()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Short trainings on one scenario (16 environments, 50 steps), each into its
// own scratch folder with the same small network; for the tests that train
// several times.
class ShortTraining : public ::testing::Test {
 protected:
  ShortTraining() { options_.progress = false; }

  // A training with the base settings, then `extra` (in this order), into
  // the scratch folder `name`; the folder.
  std::string train_into(const std::string& name, const std::vector<std::string>& extra) {
    const std::string folder = scratch_folder(name);
    options_.out_dir = folder;
    std::vector<std::string> run = {"train.hidden_sizes=[16]", "train.minibatch_size=128", "train.threads=2"};
    run.insert(run.end(), extra.begin(), extra.end());
    learning::train(learning_scenario(text_, run, folder), registry_, options_);
    return folder;
  }

  const std::string text_ = learning_scenario_text(16, 50);
  PluginRegistry registry_ = test_registry();
  learning::TrainOptions options_;
};

}  // namespace recoil::test
