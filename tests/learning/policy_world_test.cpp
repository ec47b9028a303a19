// A policy file records the world it was trained in; `recoil eval` flies it
// with its own action scaling and history, warns (and report.md says) when the
// evaluation's world is another, and reads each policy file's record once.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "recoil/bound/bound.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/policy_trigger.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/policy_world.hpp"

namespace recoil::learning {
namespace {

namespace fs = std::filesystem;

const std::string kPaper = std::string(RECOIL_SOURCE_DIR) + "/scenarios/paper.toml";
const std::string kPlugins = std::string("plugins.search_path=[\"") + RECOIL_PLUGIN_DIR + "\"]";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The world the paper's scenario flies (with `overrides`), each plugin's configuration resolved.
toml::table paper_world(std::vector<std::string> overrides = {}) {
  overrides.push_back("scenario.envs=1");
  const Scenario scenario = load_scenario(kPaper, overrides);
  PluginRegistry registry = test::test_registry();
  VecEnv env(scenario, registry, false);
  return pipeline::world_of(env);
}

// A policy file as `recoil train` writes one for that world: the pulse trigger,
// the recoil, the world recorded. Its actor commands +1 on every axis whatever
// it observes (a saturating output bias), so its commands show its action scaling.
std::string saved_policy(const std::string& dir, const toml::table& world, double max_body_rate_rad_s,
                         int64_t history_steps = 0, bool record_world = true) {
  PolicyDescription d;
  d.history_steps = history_steps;
  d.observation_size = 19 * (history_steps + 1);
  d.hidden_sizes = {4};
  d.max_collective_thrust_n = *world["action"]["max_collective_thrust_n"].value<double>();
  d.max_body_rate_rad_s = max_body_rate_rad_s;
  d.policy_dt_s = 0.01;
  d.normalize_observation = false;
  d.trigger_plugin = "pulse";
  std::ostringstream trigger;
  trigger << toml::toml_formatter(*world["trigger"]["config"].as_table());
  d.trigger_config_toml = trigger.str();
  d.disturbance_plugin = "recoil_impulse";
  toml::table recorded = world;
  recorded.insert_or_assign("action", toml::table{{"max_collective_thrust_n", d.max_collective_thrust_n},
                                                  {"max_body_rate_rad_s", max_body_rate_rad_s},
                                                  {"yaw_rate_rad_s", 0.0}});
  recorded.insert_or_assign("observation", toml::table{{"history_steps", history_steps}});
  if (record_world) d.world_toml = pipeline::world_toml(recorded);
  Mlp actor(d.observation_size, d.hidden_sizes, d.action_size, d.activation);
  {
    torch::NoGradGuard no_grad;
    actor->weight(1).zero_();
    actor->bias(1).fill_(5.0);
  }
  const std::string path = dir + "/policy_" + std::to_string(static_cast<int>(max_body_rate_rad_s)) + "_h" +
                           std::to_string(history_steps) + (record_world ? "" : "_old") + ".pt";
  save_policy_file(path, d, actor, std::vector<double>(d.observation_size, 0.0),
                   std::vector<double>(d.observation_size, 1.0));
  return path;
}

struct Evaluated {
  std::vector<std::string> warnings;
  std::string report;
  long record_reads = 0;
};

Evaluated evaluate(const std::string& dir, const std::vector<std::string>& overrides,
                   const std::vector<std::string>& policies) {
  std::vector<std::string> all = {kPlugins, "scenario.threads=1", "timing.episode_steps=300"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  const pipeline::ScenarioSource source(kPaper, all);
  pipeline::EvalRequest request;
  request.config.episodes = 1;
  for (const auto& p : policies) request.config.policies.push_back(pipeline::parse_policy_choice(p));
  request.out_dir = dir + "/out";
  request.figures = false;
  request.command = "policy_world_test";
  Evaluated result;
  request.facts.read_record = [&](const std::string& file) {
    ++result.record_reads;
    return read_policy_record(file);
  };
  request.warning = [&](const std::string& line) { result.warnings.push_back(line); };
  pipeline::run_evaluation(source, request);
  result.report = read_text(request.out_dir + "/report.md");
  return result;
}

TEST(PolicyWorld, APolicyFlownInItsOwnWorldIsNotWarnedAndTheReportSaysSo) {
  const std::string dir = test::scratch_folder("own");
  const std::string policy = saved_policy(dir, paper_world(), 3.0);
  const Evaluated e = evaluate(dir, {}, {"P=" + policy});
  EXPECT_TRUE(e.warnings.empty()) << e.warnings.front();
  EXPECT_NE(e.report.find("- P: flown in the world it was trained in\n"), std::string::npos) << e.report;
  EXPECT_EQ(e.report.find("**Warning:**"), std::string::npos);
}

TEST(PolicyWorld, APolicyFlownInAnotherWorldIsWarnedNamingEachDifferingItemInTheReportToo) {
  const std::string dir = test::scratch_folder("other");
  const std::string policy = saved_policy(dir, paper_world(), 3.0);
  const Evaluated e = evaluate(dir, {"airframe.mass_kg=4.2", "disturbance.config.duration_s=0.012", "shot.lead_time_s=0.4",
                                     "trigger.plugin=countdown"},
                               {"P=" + policy});
  ASSERT_EQ(e.warnings.size(), 1u);  // one line per policy
  const std::string& w = e.warnings[0];
  EXPECT_EQ(w.rfind("P: flown in another world than it was trained in: ", 0), 0u) << w;
  for (const char* item : {"trained with trigger 'pulse', flies under 'countdown'", "airframe.mass_kg 3.1 → 4.2",
                           "disturbance.0.config.duration_s 0.01 → 0.012", "shot.lead_time_s 0.5 → 0.4"})
    EXPECT_NE(w.find(item), std::string::npos) << item << " not in: " << w;
  EXPECT_NE(e.report.find("**Warning:** " + w), std::string::npos) << e.report;
  EXPECT_NE(e.report.find("- " + w + "\n"), std::string::npos) << e.report;
}

TEST(PolicyWorld, DifferencesWithinTheToleranceAreTheSameWorld) {
  const std::string dir = test::scratch_folder("tolerance");
  const toml::table world = paper_world();
  pipeline::PolicyRecord record;
  record.observes_trigger = true;
  record.world = world;
  EXPECT_EQ(pipeline::world_mismatch(record, paper_world({"airframe.mass_kg=3.1000000001"})), "");
  EXPECT_NE(pipeline::world_mismatch(record, paper_world({"airframe.mass_kg=3.1001"})).find("airframe.mass_kg"),
            std::string::npos);
  // A list reads as the file wrote it, not as the nearest doubles' 17 digits.
  EXPECT_NE(pipeline::world_mismatch(record, paper_world({"airframe.inertia_kg_m2=[0.05, 0.05, 0.08]"}))
                .find("airframe.inertia_kg_m2 [0.039, 0.039, 0.061] → [0.05, 0.05, 0.08]"),
            std::string::npos)
      << pipeline::world_mismatch(record, paper_world({"airframe.inertia_kg_m2=[0.05, 0.05, 0.08]"}));
  // A policy that never observed a trigger is not compared on it.
  record.observes_trigger = false;
  EXPECT_EQ(pipeline::world_mismatch(record, paper_world({"trigger.plugin=countdown"})), "");
}

TEST(PolicyWorld, APolicyFliesItsOwnActionScalingAndHistoryByDefaultAndItsOwnSettingWins) {
  const std::string dir = test::scratch_folder("scaling");
  const std::string policy = saved_policy(dir, paper_world(), 6.0, 2);
  const pipeline::ScenarioSource source(kPaper, {kPlugins, "scenario.threads=1", "timing.episode_steps=20"});
  ASSERT_EQ(source.shared().action.max_body_rate_rad_s, 3.0);  // the scenario's, 3 rad/s, H = 0
  std::vector<pipeline::PolicyChoice> choices = {pipeline::parse_policy_choice("R=" + policy),
                                                 pipeline::parse_policy_choice("R4=" + policy)};
  pipeline::add_policy_setting(choices, "R4:action.max_body_rate_rad_s=4");
  const long reads = policy_record_reads();
  pipeline::attach_policy_records(choices, read_policy_record);
  EXPECT_EQ(policy_record_reads() - reads, 1);  // one file, read once for both choices
  PluginRegistry registry = test::test_registry();
  const double expected[] = {6.0, 4.0};
  for (size_t i = 0; i < 2; ++i) {
    const Scenario flown = source.for_policy(choices[i], 1);
    EXPECT_EQ(flown.action.max_body_rate_rad_s, expected[i]);
    EXPECT_EQ(flown.observation.history_steps, 2u);  // the file's H
    EXPECT_EQ(flown.policy.name_or_path, "mlp");
    EXPECT_EQ(flown.policy.config["file"].value_or(std::string()), policy);
    // The actor commands +1: the body-rate reference is the scaling itself.
    const PolicyEvaluation run = evaluate_policy(flown, choices[i].name, {}, &registry, 1);
    ASSERT_FALSE(run.rows.at(0).empty());
    EXPECT_DOUBLE_EQ(run.rows[0].back().body_rate_cmd_rad_s[1], expected[i]);
  }
  // Flown with another scaling than its own, by its own setting: the warning names it.
  pipeline::PolicyRecord record = *choices[1].record;
  EXPECT_NE(pipeline::world_mismatch(record, pipeline::world_of(source.for_policy(choices[1], 1).resolved))
                .find("action.max_body_rate_rad_s 6 → 4"),
            std::string::npos);
}

TEST(PolicyWorld, TheShippedRobustPoliciesFlyTheirSixRadiansPerSecondWithoutASettingOfTheirOwn) {
  const pipeline::ScenarioSource source(kPaper, {});
  pipeline::EvalConfig config = pipeline::read_eval_config(source.shared());
  pipeline::attach_policy_records(config.policies, read_policy_record);
  for (const auto& policy : config.policies) {
    if (policy.name != "it_robust" && policy.name != "i_robust") continue;
    EXPECT_TRUE(policy.settings.empty()) << policy.name;
    EXPECT_EQ(source.for_policy(policy, 1).action.max_body_rate_rad_s, 6.0) << policy.name;
  }
}

TEST(PolicyWorld, AFileWithoutTheWorldRecordLoadsAndIsComparedOnWhatItCarries) {
  // The shipped files predate the record.
  const pipeline::PolicyRecord shipped = read_policy_record(std::string(RECOIL_SOURCE_DIR) + "/scenarios/policies/it_policy.pt");
  EXPECT_TRUE(shipped.world.empty());
  EXPECT_EQ(shipped.max_body_rate_rad_s, 3.0);
  EXPECT_EQ(pipeline::world_mismatch(shipped, paper_world()), "");
  EXPECT_NE(pipeline::world_mismatch(shipped, paper_world({"trigger.plugin=countdown"}))
                .find("trained with trigger 'pulse', flies under 'countdown'"),
            std::string::npos);
  // One written without it today: read as before; the report says what it carries.
  const std::string dir = test::scratch_folder("old");
  const std::string old = saved_policy(dir, paper_world(), 3.0, 0, false);
  EXPECT_TRUE(load_policy_file(old).description.world_toml.empty());
  const Evaluated e = evaluate(dir, {"airframe.mass_kg=4.2"}, {"Old=" + old});
  EXPECT_TRUE(e.warnings.empty()) << e.warnings.front();  // its airframe is not recorded
  EXPECT_NE(e.report.find("- Old: flown in the world it was trained in (its file, older than the world record"),
            std::string::npos)
      << e.report;
}

TEST(PolicyWorld, AnEvaluationReadsEachPolicyFileOnce) {
  const std::string dir = test::scratch_folder("once");
  const std::string policy = saved_policy(dir, paper_world(), 3.0);
  const Evaluated e = evaluate(dir, {}, {"A=" + policy, "B=" + policy, "hold=plugin:position_hold"});
  EXPECT_EQ(e.record_reads, 1);
}

TEST(PolicyWorld, TheWorldRecordSurvivesSaveAndLoadAndIsCheckedByTheChecksum) {
  const std::string dir = test::scratch_folder("record");
  const std::string policy = saved_policy(dir, paper_world(), 3.0);
  const pipeline::PolicyRecord r = read_policy_record(policy);
  EXPECT_EQ(r.world["airframe"]["mass_kg"].value_or(0.0), 3.1);
  EXPECT_EQ(r.world["disturbance"][0]["plugin"].value_or(std::string()), "recoil_impulse");
  EXPECT_EQ(r.world["shot"]["lead_time_s"].value_or(0.0), 0.5);
  // A changed world record is a corrupt file.
  std::string bytes = read_text(policy);
  const size_t at = bytes.find("mass_kg = 3.1");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 10] = '4';
  std::ofstream(dir + "/changed.pt", std::ios::binary) << bytes;
  EXPECT_THROW(load_policy_file(dir + "/changed.pt"), PolicyFileError);
}

// The field training widens the paper world's cannon and adds wind: the world
// its policies record is the paper world with the training's world_set (±6 rad/s,
// the thrust once the weight, five frames of history), the cannon as the world
// file gives it, no wind.
TEST(PolicyWorld, AWideningTrainingRecordsItsWorldWithoutTheWideningOrTheAddedWind) {
  const Scenario training =
      load_scenario(std::string(RECOIL_SOURCE_DIR) + "/scenarios/train_field.toml", {"scenario.envs=1", kPlugins});
  ASSERT_EQ(training.disturbances.size(), 2u);  // the widened cannon and the wind fly
  PluginRegistry registry = test::test_registry();
  VecEnv env(training, registry, false);
  const toml::table world = pipeline::world_of(env);
  const toml::array* disturbances = world["disturbance"].as_array();
  ASSERT_TRUE(disturbances);
  ASSERT_EQ(disturbances->size(), 1u);
  EXPECT_DOUBLE_EQ(world["disturbance"][0]["config"]["peak_force_min_n"].value_or(0.0), -1050.0);
  EXPECT_DOUBLE_EQ(world["disturbance"][0]["config"]["duration_s"].value_or(0.0), 0.01);
  EXPECT_DOUBLE_EQ(world["action"]["max_body_rate_rad_s"].value_or(0.0), 6.0);
  EXPECT_NEAR(world["action"]["max_collective_thrust_n"].value_or(0.0), 3.1 * 9.81, 1e-9);
  EXPECT_EQ(world["observation"]["history_steps"].value_or(int64_t{0}), 5);
  // Against the paper world flown with the policy's own scaling and history
  // (what recoil eval applies): nothing else differs.
  pipeline::PolicyRecord record;
  record.world = world;
  const std::string mismatch = pipeline::world_mismatch(record, paper_world({"action.max_body_rate_rad_s=6.0",
                                                                             "action.max_collective_thrust_n=30.411",
                                                                             "observation.history_steps=5"}));
  EXPECT_EQ(mismatch, "");
}

// The cells of metrics.csv's row for `policy` in `folder` (empty: none).
std::vector<std::string> metrics_row(const std::string& folder, const std::string& policy) {
  std::ifstream metrics(folder + "/metrics.csv");
  for (std::string line; std::getline(metrics, line);)
    if (line.rfind(policy + ",", 0) == 0) {
      std::vector<std::string> cells;
      std::stringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
      return cells;
    }
  return {};
}

// Two short episodes of the paper protocol, and a bound of one start and one
// iteration written to `out`: quick, and enough to see how each controller flies.
pipeline::ScenarioSource short_bound_protocol() {
  return pipeline::ScenarioSource(kPaper, {"timing.episode_steps=300", "shot.fire_time_min_s=1.0",
                                           "shot.fire_time_max_s=1.3", "eval.episodes=2", "scenario.threads=1", kPlugins});
}
bound::BoundRequest one_iteration_bound(const std::string& out) {
  bound::BoundRequest request;
  request.out_dir = out;
  request.options.starts = 1;
  request.options.max_iterations = 1;
  request.read_record = read_policy_record;
  return request;
}

// recoil bound flies each policy file as recoil eval does, with its recorded
// action scaling: before, it flew it_robust at the scenario's ±3 rad/s and
// reported its ‖p‖ 2.9 × the evaluation's.
TEST(PolicyWorld, TheBoundFliesEachPolicyFileWithItsOwnActionScalingAsEvalDoes) {
  const pipeline::ScenarioSource source = short_bound_protocol();
  const std::string out = test::scratch_folder("bound_records");
  bound::BoundRequest request = one_iteration_bound(out);
  bound::run_bound(source, request);
  pipeline::EvalConfig config = pipeline::read_eval_config(source.shared());
  pipeline::attach_policy_records(config.policies, read_policy_record);
  PluginRegistry registry = test::test_registry();
  int compared = 0;
  for (const auto& policy : config.policies)
    if (policy.name == "it_robust" || policy.name == "field") {
      const PolicyEvaluation run = evaluate_policy(source.for_policy(policy, 2), policy.name, {}, &registry);
      double p_norm = 0;
      for (const auto& e : run.episodes) p_norm += e.p_norm / 2;
      const std::vector<std::string> cells = metrics_row(out, policy.name);
      ASSERT_GT(cells.size(), 8u) << policy.name;
      EXPECT_NEAR(std::stod(cells.at(8)), p_norm, 1e-12) << policy.name;  // column p_norm
      ++compared;
    }
  EXPECT_EQ(compared, 2);
}

// `recoil bound --policy NAME=... --policy-set NAME:key=value`: a controller
// beside the scenario's, flown with its own setting, as `recoil eval` flies it.
TEST(PolicyWorld, TheBoundFliesAControllerGivenBesideTheScenariosWithItsOwnSetting) {
  const pipeline::ScenarioSource source = short_bound_protocol();
  const std::string out = test::scratch_folder("bound_more_policies");
  bound::BoundRequest request = one_iteration_bound(out);
  pipeline::PolicyChoice added =
      pipeline::parse_policy_choice("hold6=" + std::string(RECOIL_SOURCE_DIR) + "/scenarios/policies/anticipating_hold.toml");
  request.more_policies.push_back(added);
  request.policy_settings = {"hold6:action.max_body_rate_rad_s=6.0"};
  bound::run_bound(source, request);
  pipeline::add_policy_setting(added, "action.max_body_rate_rad_s=6.0");
  PluginRegistry registry = test::test_registry();
  const PolicyEvaluation six = evaluate_policy(source.for_policy(added, 2), "hold6", {}, &registry);
  double p_norm = 0;
  for (const auto& e : six.episodes) p_norm += e.p_norm / 2;
  const std::vector<std::string> cells = metrics_row(out, "hold6");
  ASSERT_GT(cells.size(), 8u) << "no hold6 row in metrics.csv";
  EXPECT_NEAR(std::stod(cells.at(8)), p_norm, 1e-12);  // column p_norm: flown at ±6 rad/s
  // ... which is not its flight at the scenario's ±3 rad/s.
  const PolicyEvaluation three = evaluate_policy(source.for_policy(request.more_policies.front(), 2), "hold6", {}, &registry);
  EXPECT_GT(std::abs(three.episodes[0].p_norm - six.episodes[0].p_norm), 1e-6);
}

// `recoil bound --warned --suite`: a suite with a condition the warned bound
// does not cover (the unannounced shot) is refused naming it, and leaves no
// output folder.
TEST(PolicyWorld, TheWarnedBoundRefusesASuiteNamingTheConditionItDoesNotCoverAndWritesNothing) {
  const pipeline::ScenarioSource source = short_bound_protocol();
  const std::string out = test::scratch_folder("bound_warned_suite") + "/out";
  bound::BoundRequest request = one_iteration_bound(out);
  request.options.landings = 5;
  request.episodes = 1;
  request.suite_file = std::string(RECOIL_SOURCE_DIR) + "/scenarios/robustness.toml";
  try {
    bound::run_bound(source, request);
    ADD_FAILURE() << "a suite with an unannounced shot was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("condition 'unannounced shot'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace recoil::learning
