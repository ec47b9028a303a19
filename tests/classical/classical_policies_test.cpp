// The classical baselines in the full simulation (plugins/policy/
// anticipating_hold, lq_oracle): what the trigger-aware controller may know,
// what the oracle is told, and that the oracle is the bound on its objective.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/tuning.hpp"
#include "test_support.hpp"

namespace {

using recoil::PolicyEvaluation;

PolicyEvaluation fly(const std::string& spec, uint32_t episodes, std::vector<std::string> overrides) {
  auto registry = recoil::test::registry();
  const recoil::pipeline::ScenarioSource source(recoil::test::source_path("scenarios/paper.toml"), overrides);
  const auto choice = recoil::pipeline::parse_policy_choice(spec);
  return recoil::evaluate_policy(source.for_policy(choice, episodes), choice.name, {}, &registry, episodes);
}

std::string shipped(const std::string& name) {
  return name + "=" + recoil::test::source_path("scenarios/policies/" + name + ".toml");
}

// Two flights of the same episodes whose shots land at other times (δ scaled
// by the jitter) while the warning (fire time, announced shot) stays.
struct Pair {
  PolicyEvaluation early_or_late, on_time;
};
Pair fly_with_moved_shots(const std::string& spec) {
  const std::vector<std::string> common = {"scenario.seed=777", "timing.episode_steps=600"};
  auto moved = common;
  moved.push_back("shot.jitter_s=0.05");
  auto exact = common;
  exact.push_back("shot.jitter_s=0.0");
  return {fly(spec, 6, moved), fly(spec, 6, exact)};
}

// The number of steps before the earlier shot in which the two flights' actions are identical.
void compare_until_shot(const Pair& pair, bool expect_identical) {
  int differing_before_shot = 0;
  for (size_t e = 0; e < pair.on_time.traces.size(); ++e) {
    const auto& a = pair.early_or_late.traces[e];
    const auto& b = pair.on_time.traces[e];
    ASSERT_EQ(a.fire_time_s, b.fire_time_s);  // the same warning
    ASSERT_GT(std::abs(a.shot_time_s - b.shot_time_s), 1e-3) << "episode " << e << ": the shot did not move";
    // The shot landing in step s first shows in the state of step s + 1.
    const size_t last = static_cast<size_t>(std::floor(std::min(a.shot_time_s, b.shot_time_s) / a.dt_s + 1e-9));
    for (size_t k = 0; k <= last; ++k)
      if (a.action[k] != b.action[k]) ++differing_before_shot;
    // After the shots the flights differ (the comparison is not vacuous).
    bool differ_after = false;
    for (size_t k = last + 2; k < a.action.size() && !differ_after; ++k) differ_after = a.action[k] != b.action[k];
    EXPECT_TRUE(differ_after) << "episode " << e;
  }
  if (expect_identical)
    EXPECT_EQ(differing_before_shot, 0) << "the actions moved with the true shot time before it landed";
  else
    EXPECT_GT(differing_before_shot, 0) << "the oracle did not use the true shot time";
}

TEST(AnticipatingHold, UsesNoPrivilegedFactTheTrueShotTimeMovedChangesNoActionBeforeTheShot) {
  compare_until_shot(fly_with_moved_shots(shipped("anticipating_hold")), true);
  compare_until_shot(fly_with_moved_shots(shipped("anticipating_hold_aim")), true);
}

TEST(LqOracle, IsToldTheTrueShotTimeItsActionsMoveWithIt) {
  // The same comparison catches a policy that reads the facts: the oracle does.
  compare_until_shot(fly_with_moved_shots(shipped("lq_oracle")), false);
}

struct Score {
  double p_x = 0, p_norm = 0, max_aim_deg = 0;
  int lost = 0;
};
Score score(const PolicyEvaluation& run) {
  Score s;
  const size_t n = run.episodes.size();
  for (size_t e = 0; e < n; ++e) {
    s.p_x += run.episodes[e].p_x / n;
    s.p_norm += run.episodes[e].p_norm / n;
    s.lost += run.episodes[e].crashed;
    const auto& t = run.traces[e];
    const size_t shot_step = static_cast<size_t>(std::floor(t.shot_time_s / t.dt_s + 1e-9));
    s.max_aim_deg = std::max(s.max_aim_deg, recoil::aim_angles(run.rows[e].at(shot_step).attitude_wxyz).error_deg);
  }
  return s;
}

// The paper protocol (scenarios/paper.toml), 32 episodes, an evaluation seed
// used by no tuning: the oracle's objective is Σ‖e_p‖² (its LQ position cost),
// so the mean ‖p‖; with the aim weight, ‖p‖ with the aim error at the shot ≤ 3°.
TEST(LqOracle, IsAtLeastAsGoodAsEveryOtherControllerOnItsOwnObjective) {
  const std::vector<std::string> paper = {"scenario.seed=777"};
  const Score oracle = score(fly(shipped("lq_oracle"), 32, paper));
  const Score oracle_aim = score(fly(shipped("lq_oracle_aim"), 32, paper));
  const Score hold = score(fly("position_hold=plugin:position_hold", 32, paper));
  const Score anticipating = score(fly(shipped("anticipating_hold"), 32, paper));
  const Score anticipating_aim = score(fly(shipped("anticipating_hold_aim"), 32, paper));
  for (const Score* s : {&oracle, &oracle_aim, &hold, &anticipating, &anticipating_aim}) EXPECT_EQ(s->lost, 0);
  EXPECT_LE(oracle.p_norm, hold.p_norm);
  EXPECT_LE(oracle.p_norm, anticipating.p_norm);
  EXPECT_LE(oracle.p_norm, anticipating_aim.p_norm);
  EXPECT_LE(oracle_aim.max_aim_deg, 3.0);
  EXPECT_LE(anticipating_aim.max_aim_deg, 3.0);
  EXPECT_LE(oracle_aim.p_norm, anticipating_aim.p_norm);
#ifdef RECOIL_WITH_TORCH
  const Score it = score(fly("IT=" + recoil::test::source_path("scenarios/policies/it_policy.pt"), 32, paper));
  EXPECT_LE(oracle.p_norm, it.p_norm);
#endif
}

}  // namespace
