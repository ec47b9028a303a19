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

// The mean of `metric` (&EpisodeMetrics::p_x, ::p_norm, ::aim_error_deg, ...)
// over the file's first `episodes` episodes, the policy flown with `policy_settings`.
inline double evaluated_mean(const std::string& scenario_file, const std::string& policy_file, uint32_t episodes,
                             double EpisodeMetrics::*metric, const std::vector<std::string>& policy_settings = {}) {
  PluginRegistry registry = test_registry();
  const pipeline::ScenarioSource source(scenario_file, {});
  pipeline::PolicyChoice choice;
  choice.name = "X";
  choice.source = pipeline::PolicySource::policy_file;
  choice.path = policy_file;
  for (const std::string& setting : policy_settings) pipeline::add_policy_setting(choice, setting);
  const PolicyEvaluation run = evaluate_policy(source.for_policy(choice, episodes), "X", {}, &registry);
  double sum = 0;
  for (const EpisodeMetrics& e : run.episodes) sum += e.*metric;
  return sum / static_cast<double>(run.episodes.size());
}

}  // namespace recoil::test
