// The robustness suite: conditions read from a file and applied as
// overrides, every policy flown on the same episodes of each condition, a
// lost cell counted and marked, the three outputs (CSV, markdown, heat map),
// and bad suites refused at their file:line before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "recoil/core/diagnostics.hpp"
#include "recoil/pipeline/robustness.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace recoil::pipeline;

std::string write_scenario(const recoil::test::ScratchDir& dir) {
  const std::string path = (dir.path() / "eval.toml").string();
  std::ofstream(path) << "[scenario]\nseed = 11\n[shot]\nfire_time_min_s = 1.0\nfire_time_max_s = 1.5\n"
                         "[timing]\nepisode_steps = 300\n[reward]\nmax_error_m = 5.0\n"
                         "[disturbance]\nplugin = \"recoil_impulse\"\n";
  return path;
}

const char* kSuite =
    "[suite]\nname = \"small\"\nepisodes = 3\nseed = 5\n"
    "[[suite.policy]]\nname = \"soft\"\nfile = \"plugin:position_hold,position_gain_per_s2=0.5\"\n"
    "[[condition]]\nname = \"as is\"\nset = []\n"
    "[[condition]]\nname = \"no shot (100 %)\"\nset = [\"shot.false_alarm_probability=1.0\"]\n"
    "[[condition]]\nname = \"huge shot, 50 ms\"\nset = [\"disturbance.config.peak_force_min_n=-20000.0\", "
    "\"disturbance.config.peak_force_max_n=-20000.0\", \"disturbance.config.duration_s=0.05\"]\n";

TEST(RobustnessSuite, FliesEveryPolicyOnEveryConditionAndMarksTheLostCells) {
  recoil::test::ScratchDir dir("robustness");
  const ScenarioSource source(write_scenario(dir), {});
  const RobustnessSuite suite = parse_robustness_suite(kSuite, (dir.path() / "suite.toml").string());
  ASSERT_EQ(suite.conditions.size(), 3u);
  EXPECT_EQ(suite.conditions[2].location, (dir.path() / "suite.toml").string() + ":14");
  auto registry = recoil::test::registry();
  const RobustnessResult result =
      run_robustness(source, {parse_policy_choice("stiff=plugin:position_hold")}, suite, {}, &registry);
  ASSERT_EQ(result.policies, (std::vector<std::string>{"stiff", "soft"}));
  ASSERT_EQ(result.cells.size(), 6u);
  for (const auto& cell : result.cells) EXPECT_EQ(cell.summary.episodes, 3u);
  // Without a shot position_hold holds the hover exactly; a 1000 N s kick on
  // 3.1 kg (323 m/s) leaves the 5 m sphere in every episode.
  EXPECT_LT(result.cell(1, 0).summary.p_norm.mean, 1e-9);
  EXPECT_GT(result.cell(0, 0).summary.p_norm.mean, 0.05);
  EXPECT_EQ(result.cell(0, 0).summary.lost, 0);
  EXPECT_EQ(result.cell(2, 0).summary.lost, 3);
  EXPECT_EQ(result.cell(2, 1).summary.lost, 3);
  // The same episodes for every policy: the seed is the suite's.
  EXPECT_NE(result.cell(0, 0).summary.p_norm.mean, result.cell(0, 1).summary.p_norm.mean);

  const auto files = write_robustness((dir.path() / "out").string(), result, suite, "recoil eval test");
  ASSERT_EQ(files.size(), 4u);  // and robustness_scenarios.toml
  const std::string csv = recoil::test::read_file(files[0]);
  EXPECT_NE(csv.find("policy,condition,episodes,p_x_m"), std::string::npos);
  EXPECT_NE(csv.find("stiff,\"huge shot, 50 ms\",3,"), std::string::npos) << "a name with a comma is quoted";
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  const std::string md = recoil::test::read_file(files[1]);
  EXPECT_NE(md.find("| huge shot, 50 ms |"), std::string::npos);
  EXPECT_NE(md.find("**lost 3/3**"), std::string::npos);
  EXPECT_NE(md.find("`shot.false_alarm_probability=1.0`"), std::string::npos);
  EXPECT_NE(md.find("| no shot (100 %) |"), std::string::npos);
  const std::string png = recoil::test::read_file(files[2]);
  ASSERT_GT(png.size(), 2000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

// scenarios/paper.toml flies the classical references in [eval] and its suite
// names them too: flown once. The same name for another policy is an error.
TEST(RobustnessSuite, ASuitePolicyTheEvaluationFliesAlreadyIsFlownOnce) {
  recoil::test::ScratchDir dir("robustness_once");
  const RobustnessSuite suite = parse_robustness_suite(kSuite, (dir.path() / "suite.toml").string());
  const PolicyChoice soft = parse_policy_choice("soft=plugin:position_hold,position_gain_per_s2=0.5");
  const PolicyChoice stiff = parse_policy_choice("stiff=plugin:position_hold");
  std::vector<std::string> names;
  for (const auto& p : robustness_policies({stiff, soft}, suite)) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"stiff", "soft"}));

  const PolicyChoice other_soft = parse_policy_choice("soft=plugin:position_hold,position_gain_per_s2=0.7");
  const std::vector<PolicyChoice> both = robustness_policies({other_soft}, suite);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_THROW(check_eval_config(EvalConfig{3, both, ""}), std::invalid_argument);
}

TEST(RobustnessSuite, BadConditionsAreErrorsAtTheirLineBeforeAnyWork) {
  recoil::test::ScratchDir dir("robustness_bad");
  const ScenarioSource source(write_scenario(dir), {});
  const std::string file = (dir.path() / "suite.toml").string();
  const RobustnessSuite suite = parse_robustness_suite(
      "[suite]\nepisodes = 2\n[[condition]]\nname = \"ok\"\nset = []\n"
      "[[condition]]\nname = \"typo\"\nset = [\"shot.false_alarm_probabilty=1.0\"]\n"
      "[[condition]]\nname = \"too likely\"\nset = [\"shot.false_alarm_probability=1.5\"]\n",
      file);
  const auto errors = recoil::test::scenario_errors([&] { check_robustness_suite(source, suite); });
  EXPECT_TRUE(recoil::test::any_contains(errors, {file + ":6", "condition 'typo'", "false_alarm_probability"}))
      << recoil::test::joined(errors);
  EXPECT_TRUE(recoil::test::any_contains(errors, {file + ":9", "condition 'too likely'"})) << recoil::test::joined(errors);
  // run_robustness checks first: nothing flown, nothing written.
  auto registry = recoil::test::registry();
  EXPECT_THROW(run_robustness(source, {parse_policy_choice("p=plugin:position_hold")}, suite, {}, &registry),
               recoil::ScenarioError);

  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"[suite]\nepisodes = 0\n[[condition]]\nname = \"a\"\n", ":2"},
           {"[suite]\nepisodes = 2\n", "names no [[condition]]"},
           {"[[condition]]\nname = \"a\"\n[[condition]]\nname = \"a\"\n", "a second condition named 'a' (the first at"},
           {"[[condition]]\nname = \"a\"\nsett = []\n", ":3"},
           {"[[condition]]\nset = []\n", "needs a name"}}) {
    const auto messages = recoil::test::scenario_errors([&] { parse_robustness_suite(text, file); });
    EXPECT_TRUE(recoil::test::any_contains(messages, {expected})) << text << "\n" << recoil::test::joined(messages);
  }
}

TEST(RobustnessSuite, AThirdConditionOfTheSameNameIsReportedOnceAndKeysAreCheckedWithoutAScenario) {
  const std::string file = "suite.toml";
  const auto messages = recoil::test::scenario_errors([&] {
    parse_robustness_suite("[[condition]]\nname = \"c\"\n[[condition]]\nname = \"c\"\n[[condition]]\nname = \"c\"\n", file);
  });
  EXPECT_EQ(messages.size(), 2u) << recoil::test::joined(messages);
  const RobustnessSuite typo = parse_robustness_suite(
      "[[condition]]\nname = \"ok\"\nset = [\"shot.false_alarm_probability=0.5\"]\n"
      "[[condition]]\nname = \"typo\"\nset = [\"variation.mass_scal=[1.0, 1.1]\"]\n",
      file);
  const auto errors = recoil::test::scenario_errors([&] { check_robustness_suite_keys(typo); });
  ASSERT_EQ(errors.size(), 1u) << recoil::test::joined(errors);
  EXPECT_TRUE(recoil::test::any_contains(errors, {"suite.toml:4", "condition 'typo'", "mass_scale"}));
}

}  // namespace

namespace {

const char* kScaledSuite =
    "[suite]\nepisodes = 1\n"
    "[[condition]]\nname = \"stronger, longer, heavier\"\nforce_scale = 1.3\nduration_scale = 2.0\nmass_scale = 1.15\n";

std::string write_world_scenario(const recoil::test::ScratchDir& dir, double peak_min_n, double peak_max_n,
                                 double duration_s) {
  const std::string path = (dir.path() / ("eval_" + std::to_string(int(-peak_min_n)) + ".toml")).string();
  std::ofstream(path) << "[timing]\nepisode_steps = 200\n[shot]\nfire_time_min_s = 0.5\nfire_time_max_s = 1.0\n"
                         "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\npeak_force_min_n = "
                      << peak_min_n << "\npeak_force_max_n = " << peak_max_n << "\nduration_s = " << duration_s
                      << "\nshots = 1\n";
  return path;
}

double config_number(const recoil::Scenario& s, const char* key) {
  return s.disturbances.at(0).config[key].value_or(std::nan(""));
}

}  // namespace

// "+30 %" means +30 % of the cannon the scenario flies: hand-computed,
// 1400 N ± 5 % (−1470 … −1330 N) × 1.3 = −1911 … −1729 N, a mean of 1820 N;
// 12 ms × 2 = 24 ms; the real mass drawn × 1.15. On the paper's cannon the
// same condition is −1365 … −1235 N and 20 ms.
TEST(RobustnessSuite, ARelativeConditionScalesWithTheScenariosWorld) {
  recoil::test::ScratchDir dir("robustness");
  const RobustnessSuite suite = parse_robustness_suite(kScaledSuite, (dir.path() / "suite.toml").string());
  ASSERT_EQ(suite.conditions.size(), 1u);
  EXPECT_DOUBLE_EQ(suite.conditions[0].force_scale, 1.3);

  const ScenarioSource heavy(write_world_scenario(dir, -1470.0, -1330.0, 0.012), {});
  const recoil::Scenario on_heavy = condition_source(heavy, suite, suite.conditions[0]).shared();
  EXPECT_NEAR(config_number(on_heavy, "peak_force_min_n"), -1911.0, 1e-9);
  EXPECT_NEAR(config_number(on_heavy, "peak_force_max_n"), -1729.0, 1e-9);
  EXPECT_NEAR(-(config_number(on_heavy, "peak_force_min_n") + config_number(on_heavy, "peak_force_max_n")) / 2, 1820.0, 1e-9);
  EXPECT_NEAR(config_number(on_heavy, "duration_s"), 0.024, 1e-15);
  EXPECT_EQ(on_heavy.disturbances.at(0).config["shots"].value_or(int64_t{0}), 1);  // no unit: not scaled
  EXPECT_DOUBLE_EQ(on_heavy.variation.mass_scale.min, 1.15);
  EXPECT_DOUBLE_EQ(on_heavy.variation.mass_scale.max, 1.15);
  EXPECT_EQ(on_heavy.seed, suite.seed);

  const ScenarioSource paper(write_world_scenario(dir, -1050.0, -950.0, 0.01), {});
  const recoil::Scenario on_paper = condition_source(paper, suite, suite.conditions[0]).shared();
  // Exactly the absolute values the suite used to state for the paper's cannon.
  EXPECT_EQ(config_number(on_paper, "peak_force_min_n"), -1365.0);
  EXPECT_EQ(config_number(on_paper, "peak_force_max_n"), -1235.0);
  EXPECT_EQ(config_number(on_paper, "duration_s"), 0.02);
}

TEST(RobustnessSuite, AScaleWithNothingToScaleIsRefusedAtTheCondition) {
  recoil::test::ScratchDir dir("robustness");
  const std::string file = (dir.path() / "suite.toml").string();
  const RobustnessSuite suite = parse_robustness_suite(kScaledSuite, file);
  const ScenarioSource defaults(write_scenario(dir), {});  // the cannon's forces are the plugin's defaults
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] { check_robustness_suite(defaults, suite); }),
                      file + ":3: condition 'stronger, longer, heavier': force_scale", "states no such value");
  EXPECT_SOME_MESSAGE(recoil::test::scenario_errors([&] {
                        parse_robustness_suite("[[condition]]\nname = \"x\"\nforce_scale = -1.0\n", file);
                      }),
                      "condition[0].force_scale");
}
