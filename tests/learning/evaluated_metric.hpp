// What `recoil eval FILE --episodes N --policy X=policy` reports as the mean
// of one episode metric, for tests that check a training's numbers against
// an evaluation of the policy it wrote.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "learning_fixture.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"

namespace recoil::test {

// The file's first `episodes` episodes as `recoil eval` flies the policy, with `policy_settings`.
inline std::vector<EpisodeMetrics> evaluated_episodes(const std::string& scenario_file, const std::string& policy_file,
                                                      uint32_t episodes,
                                                      const std::vector<std::string>& policy_settings = {}) {
  PluginRegistry registry = test_registry();
  const pipeline::ScenarioSource source(scenario_file, {});
  pipeline::PolicyChoice choice;
  choice.name = "X";
  choice.source = pipeline::PolicySource::policy_file;
  choice.path = policy_file;
  for (const std::string& setting : policy_settings) pipeline::add_policy_setting(choice, setting);
  return evaluate_policy(source.for_policy(choice, episodes), "X", {}, &registry).episodes;
}

// The mean of `metric` (&EpisodeMetrics::p_x, ::p_norm, ::aim_error_deg, ...) over those episodes.
inline double evaluated_mean(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes,
                             double EpisodeMetrics::*metric, const std::vector<std::string>& policy_settings = {}) {
  const std::vector<EpisodeMetrics> run = evaluated_episodes(scenario_file, policy_file, episodes, policy_settings);
  double sum = 0;
  for (const EpisodeMetrics& e : run) sum += e.*metric;
  return sum / static_cast<double>(run.size());
}

}  // namespace recoil::test
