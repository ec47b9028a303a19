// The protocol's promise: every policy meets the same episodes — the same
// initial states, fire and shot times and shot impulses — and the same
// evaluation gives the same numbers twice.
#include <gtest/gtest.h>

#include <fstream>

#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "test_support.hpp"

namespace {

// The policy `--policy text` names, on `episodes` episodes of the scenario file.
recoil::PolicyEvaluation evaluate(const std::string& file, const std::vector<std::string>& overrides,
                                  const std::string& text, uint32_t episodes, recoil::PluginRegistry& registry) {
  const recoil::pipeline::ScenarioSource source(file, overrides);
  const recoil::pipeline::PolicyChoice policy = recoil::pipeline::parse_policy_choice(text);
  return recoil::evaluate_policy(source.for_policy(policy, episodes), policy.name, {}, &registry);
}

std::string write_scenario(const recoil::test::ScratchDir& dir) {
  const std::string path = (dir.path() / "eval.toml").string();
  std::ofstream(path) << "[scenario]\nseed = 11\n[initial]\nposition_m = [0.2, 0.2, 0.2]\n"
                         "[shot]\nfire_time_min_s = 1.0\nfire_time_max_s = 2.0\n[timing]\nepisode_steps = 400\n"
                         "[reward]\nmax_error_m = 50.0\n";
  return path;
}

TEST(SharedEpisodes, DifferentPoliciesMeetIdenticalConditions) {
  recoil::test::ScratchDir dir("eval");
  const std::string file = write_scenario(dir);
  auto registry = recoil::test::registry();
  const auto stiff = evaluate(file, {}, "stiff=plugin:position_hold", 5, registry);
  const auto soft = evaluate(file, {}, "soft=plugin:position_hold,position_gain_per_s2=0.5", 5, registry);
  ASSERT_EQ(stiff.traces.size(), 5u);
  bool trajectories_differ = false;
  for (size_t e = 0; e < 5; ++e) {
    const auto &a = stiff.traces[e], &b = soft.traces[e];
    EXPECT_EQ(a.fire_time_s, b.fire_time_s);
    EXPECT_EQ(a.shot_time_s, b.shot_time_s);
    EXPECT_EQ(a.impulse_body_x_n_s, b.impulse_body_x_n_s);
    EXPECT_NEAR(a.impulse_body_x_n_s, -10.0, 0.05 * 10 + 0.5 * 10 * 0.05 + 1e-9);  // ±5 % force, ±5 % duration
    EXPECT_EQ(a.position_m[0], b.position_m[0]);  // the same initial state
    trajectories_differ |= a.position_m.back() != b.position_m.back();
  }
  EXPECT_TRUE(trajectories_differ) << "the two policies should fly differently";
  // Episodes differ from one another (each has its own stream).
  EXPECT_NE(stiff.traces[0].fire_time_s, stiff.traces[1].fire_time_s);
}

TEST(SharedEpisodes, TheSameEvaluationTwiceGivesIdenticalNumbers) {
  recoil::test::ScratchDir dir("eval");
  const std::string file = write_scenario(dir);
  auto registry = recoil::test::registry();
  const auto first = evaluate(file, {}, "hold=plugin:position_hold", 3, registry);
  const auto second = evaluate(file, {"scenario.threads=1"}, "hold=plugin:position_hold", 3, registry);
  EXPECT_EQ(first.timeseries_csv, second.timeseries_csv);
  for (size_t e = 0; e < 3; ++e) {
    EXPECT_EQ(first.episodes[e].p_norm, second.episodes[e].p_norm);
    EXPECT_EQ(first.episodes[e].effort, second.episodes[e].effort);
  }
}

}  // namespace
