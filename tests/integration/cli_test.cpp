// The `recoil` command end to end: exit codes (0 ok, 1 bad input, 3
// diverged), one-line "file:line: key: message" errors on stderr, and the
// files a rollout leaves behind (or does not).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <regex>
#include <sstream>

#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/rollout.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using recoil::test::ScratchDir;

struct CliRun {
  int exit_code = -1;  // -1: killed by a signal
  std::string out, err;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

// Runs `recoil <args>` with RECOIL_PLUGIN_PATH set to `plugin_path` ("" = none).
// `env`: more VAR=value assignments for the command.
CliRun recoil_cli(const std::string& args, const std::string& plugin_path = "", const std::string& env = "") {
  ScratchDir io("io");
  // In a sanitizer build an ASan report would exit 1, the code of "bad input":
  // give it its own code, and look for reports on stderr as well.
  const std::string command = "ASAN_OPTIONS=exitcode=86 RECOIL_PLUGIN_PATH=" + quote(plugin_path) + " " + env + " " +
                              quote(RECOIL_TEST_BINARY) + " " + args + " >" + quote(io / "out") + " 2>" +
                              quote(io / "err");
  const int status = std::system(command.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = recoil::test::read_file(io / "out");
  r.err = recoil::test::read_file(io / "err");
  EXPECT_NE(r.exit_code, 86) << "sanitizer report:\n" << r.err;
  EXPECT_EQ(r.err.find("Sanitizer"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("runtime error:"), std::string::npos) << r.err;
  return r;
}

std::string shipped_scenario() { return quote(recoil::test::source_path("scenarios/hover_one_shot.toml")); }
std::string fixture(const std::string& name) { return quote(recoil::test::fixture_scenario(name)); }

#define EXPECT_EXIT_CODE(run, code) \
  EXPECT_EQ((run).exit_code, code) << "stdout:\n" << (run).out << "stderr:\n" << (run).err

// Every stderr line is one "recoil <command>: error: ..." message.
void expect_one_line_errors(const CliRun& r, const std::string& command) {
  std::istringstream lines(r.err);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("rollout: step", 0) == 0) continue;  // progress lines
    EXPECT_EQ(line.rfind("recoil " + command + ": error: ", 0), 0u) << line;
    ++count;
  }
  EXPECT_GE(count, 1);
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

TEST(Cli, ValidateShippedScenarioExitsZero) {
  const CliRun r = recoil_cli("validate " + shipped_scenario());
  EXPECT_EXIT_CODE(r, 0);
  EXPECT_CONTAINS(r.out, "ok");
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// A world file holds only world keys, and the shipped protocol, its suite (whose
// relative conditions need the cannon's force and duration) and the field
// recipe must all accept every world shipped, not just the paper drone's.
TEST(Cli, EveryShippedWorldValidatesWithTheProtocolItsSuiteAndTheFieldRecipe) {
  std::vector<std::string> worlds;
  for (const auto& e : fs::directory_iterator(recoil::test::source_path("scenarios/worlds")))
    if (e.path().extension() == ".toml") worlds.push_back(e.path().string());
  EXPECT_GE(worlds.size(), 4u);
  for (const auto& world : worlds) {
    const CliRun paper =
        recoil_cli("validate " + quote(recoil::test::source_path("scenarios/paper.toml")) + " --world " + quote(world));
    EXPECT_EXIT_CODE(paper, 0) << world;
    EXPECT_CONTAINS(paper.out, "robustness suite 'robustness' (17 conditions) checked against it");
#ifdef RECOIL_WITH_TORCH
    const CliRun field = recoil_cli("validate " + quote(recoil::test::source_path("scenarios/train_field.toml")) +
                                    " --world " + quote(world));
    EXPECT_EXIT_CODE(field, 0) << world;
#endif
  }
}

TEST(Cli, ValidateBadScenarioPrintsFileLineKeyMessageAndExitsOne) {
  const std::string file = recoil::test::fixture_scenario("misspelt_key.toml");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":5: airframe.mas_kg: unknown key (did you mean 'mass_kg'?)");
  expect_one_line_errors(r, "validate");
  EXPECT_TRUE(r.out.empty()) << r.out;
}

#ifdef RECOIL_WITH_TORCH
TEST(Cli, ValidateChecksTheTrainSectionAsTrainDoes) {
  const std::string file = recoil::test::fixture_scenario("misspelt_train_key.toml");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":3: train.epoch: unknown key (did you mean 'epochs'?)");
  expect_one_line_errors(r, "validate");
  EXPECT_EXIT_CODE(recoil_cli("validate " + quote(recoil::test::source_path("scenarios/train_it_policy.toml"))), 0);
}
#endif

TEST(Cli, ValidateChecksTheEvalSectionAsRunDoes) {
  ScratchDir dir("scenario");
  const std::string file = dir / "bad_eval_key.toml";
  recoil::test::write_file(file, "[eval]\nepisode = 2\n[[eval.policy]]\nname = \"hold\"\nfile = \"plugin:position_hold\"\n"
                                 "sett = [\"observation.history_steps=2\"]\n");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":2: eval.episode: unknown key (did you mean 'episodes'?)");
  EXPECT_CONTAINS(r.err, file + ":6: eval.policy[0].sett: unknown key (did you mean 'set'?)");
  expect_one_line_errors(r, "validate");
  EXPECT_TRUE(r.out.empty()) << r.out;
  const std::string good = dir / "good_eval.toml";
  recoil::test::write_file(good, "[eval]\nepisodes = 2\n[[eval.policy]]\nname = \"hold\"\nfile = \"plugin:position_hold\"\n");
  EXPECT_EXIT_CODE(recoil_cli("validate " + quote(good)), 0);
}

TEST(Cli, ValidateChecksASweepFileWithFileLineAndKey) {
  ScratchDir dir("sweep");
  const std::string file = dir / "bad_sweep_key.toml";
  const std::string head = "[sweep]\neval_scenario = " + quote(recoil::test::source_path("scenarios/hover_one_shot.toml")) +
                           "\ntrain_scenario = " + quote(recoil::test::source_path("scenarios/train_it_policy.toml")) + "\n";
  recoil::test::write_file(file, head + "paralel = 2\n[[sweep.axis]]\nkey = \"seed\"\nvalues = [1]\n");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":4: sweep.paralel: unknown key (did you mean 'parallel'?)");
  expect_one_line_errors(r, "validate");
  // An axis key the jobs' scenarios would refuse fails here, before any job runs.
  recoil::test::write_file(file, head + "[[sweep.axis]]\nkey = \"observation.histroy_steps\"\nvalues = [1]\n");
  const CliRun axis = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(axis, 1);
  EXPECT_CONTAINS(axis.err, "observation.histroy_steps: unknown key (did you mean 'history_steps'?)");
  EXPECT_CONTAINS(axis.err, "(job observation.histroy_steps=1 of " + file + ")");
  expect_one_line_errors(axis, "validate");
  for (const char* shipped : {"scenarios/sweeps/table2.toml", "scenarios/sweeps/table3.toml"}) {
    const CliRun ok = recoil_cli("validate " + quote(recoil::test::source_path(shipped)));
    EXPECT_EXIT_CODE(ok, 0);
    EXPECT_CONTAINS(ok.out, "ok (sweep 'table");
  }
}

#ifdef RECOIL_WITH_TORCH
TEST(Cli, ValidateChecksTheTrainSectionOfASweepsJobs) {
  ScratchDir dir("sweep");
  const std::string file = dir / "bad_train_key.toml";
  recoil::test::write_file(file, "[sweep]\neval_scenario = " + quote(recoil::test::source_path("scenarios/hover_one_shot.toml")) +
                                     "\ntrain_scenario = " + quote(recoil::test::source_path("scenarios/train_it_policy.toml")) +
                                     "\ntrain_overrides = [\"train.epoch=3\"]\n[[sweep.axis]]\nkey = \"seed\"\nvalues = [1, 2]\n");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, "--set: train.epoch: unknown key (did you mean 'epochs'?) (job seed1 of " + file + ")");
  expect_one_line_errors(r, "validate");
}
#endif

TEST(Cli, ValidateMalformedTomlExitsOne) {
  const std::string file = recoil::test::fixture_scenario("malformed.toml");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":4:");
  EXPECT_CONTAINS(r.err, "malformed TOML");
  expect_one_line_errors(r, "validate");
}

TEST(Cli, ValidateChecksPluginConfigurationWithFileLineAndKey) {
  ScratchDir dir("scenario");
  const std::string file = dir / "bad_plugin_key.toml";
  recoil::test::write_file(file, "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\nduraton_s = 0.01\n");
  const CliRun r = recoil_cli("validate " + quote(file));
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, file + ":4: disturbance.config.duraton_s: unknown key (did you mean 'duration_s'?)");
  const CliRun set = recoil_cli("validate " + shipped_scenario() + " --set disturbance.config.duration_s=1e9");
  EXPECT_EXIT_CODE(set, 1);
  EXPECT_CONTAINS(set.err, "--set: disturbance.config.duration_s: must be in");
}

TEST(Cli, ValidateRefusesBadPluginFilesWithOneLineErrors) {
  struct Case {
    std::string file, expect;
  };
  for (const Case& c : {Case{"disturbance_wrong_abi.so", "ABI " + std::to_string(RECOIL_ABI_VERSION + 1)},
                        Case{"disturbance_not_a_plugin.so", "not a recoil plugin"},
                        Case{"disturbance_garbage.so", "cannot load shared library"},
                        Case{"disturbance_bad_struct_size.so", "size"},
                        Case{"disturbance_misfiled.so", "is a trigger plugin, not a disturbance plugin"},
                        Case{"disturbance_missing.so", "no such plugin file"}}) {
    const std::string path = recoil::test::fixture_plugin_dir() + "/" + c.file;
    const CliRun r = recoil_cli("validate " + shipped_scenario() + " --set disturbance.plugin=" + quote(path));
    EXPECT_EXIT_CODE(r, 1);
    EXPECT_CONTAINS(r.err, "--set: disturbance.plugin: " + path);
    EXPECT_CONTAINS(r.err, c.expect);
    expect_one_line_errors(r, "validate");
  }
}

TEST(Cli, ValidateFindsPluginsThroughRecoilPluginPath) {
  const CliRun with = recoil_cli("validate " + fixture("fixture_hover.toml"), recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(with, 0);
  const CliRun without = recoil_cli("validate " + fixture("fixture_hover.toml"));
  EXPECT_EXIT_CODE(without, 1);
  EXPECT_CONTAINS(without.err, "no controller plugin named 'hover_hold'");
  EXPECT_CONTAINS(without.err, "no policy plugin named 'zero'");
}

TEST(Cli, ValidateRunsPluginSideChecksInCreate) {
  const CliRun r = recoil_cli("validate " + fixture("fixture_hover.toml") +
                               " --set disturbance.plugin=throws --set disturbance.config.where=create",
                           recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, "disturbance plugin 'throws': fixture failure in create()");
}

TEST(Cli, PluginsListsEveryFirstPartyPluginWithKindAndKeys) {
  const CliRun r = recoil_cli("plugins");
  EXPECT_EXIT_CODE(r, 0);
  EXPECT_CONTAINS(r.out, recoil::test::builtin_plugin_dir());  // the folder beside the binary
  // The issue's built-in plugins, at least.
  for (const char* kind_and_name : {"disturbance recoil_impulse", "disturbance none", "trigger pulse",
                                    "trigger countdown", "trigger countup", "trigger none", "controller rate_pid",
                                    "policy position_hold"}) {
    std::string kind(kind_and_name), name;
    name = kind.substr(kind.find(' ') + 1);
    kind = kind.substr(0, kind.find(' '));
    EXPECT_TRUE(std::regex_search(r.out, std::regex("(^|\\n)" + kind + " +" + name + " +ABI " +
                                                    std::to_string(RECOIL_ABI_VERSION))))
        << kind << " " << name << " not listed:\n"
        << r.out;
  }
  // Every plugin in the folder, with every config key.
  int count = 0;
  for (const auto& entry : fs::directory_iterator(recoil::test::builtin_plugin_dir())) {
    if (entry.path().extension() != ".so") continue;
    const auto library = recoil::PluginLibrary::open(entry.path().string());
    const recoil_plugin& d = library->descriptor();
    ++count;
    EXPECT_CONTAINS(r.out, entry.path().string());
    for (uint32_t k = 0; k < d.config_key_count; ++k)
      EXPECT_TRUE(std::regex_search(r.out, std::regex("\\n +" + std::string(d.config_keys[k].name) + " +=")))
          << d.name << "." << d.config_keys[k].name << " not listed";
  }
  EXPECT_CONTAINS(r.out, std::to_string(count) + " plugins");
  // Test fixtures live elsewhere and are not listed.
  EXPECT_EQ(r.out.find("hover_hold"), std::string::npos);
  EXPECT_EQ(r.out.find("skipped"), std::string::npos) << r.out;
}

TEST(Cli, PluginsListsBrokenLibrariesAsSkippedWithoutCrashing) {
  const CliRun r = recoil_cli("plugins --plugin-path " + quote(recoil::test::fixture_plugin_dir()));
  EXPECT_EXIT_CODE(r, 0);
  EXPECT_CONTAINS(r.out, "hover_hold");
  for (const char* bad : {"disturbance_wrong_abi.so", "disturbance_not_a_plugin.so", "disturbance_garbage.so",
                          "disturbance_bad_struct_size.so"})
    EXPECT_TRUE(std::regex_search(r.out, std::regex("skipped [^\\n]*" + std::string(bad)))) << bad << "\n" << r.out;
}

TEST(Cli, PluginsSaysWhichPolicyReadsPrivilegedFacts) {
  const CliRun r = recoil_cli("plugins --plugin-path " + quote(recoil::test::fixture_plugin_dir()));
  EXPECT_EXIT_CODE(r, 0);
  // The flagged probe says it; the same probe without the flag does not.
  EXPECT_TRUE(std::regex_search(
      r.out, std::regex("\\npolicy +privileged_probe +ABI 2[^\\n]*\\n[^\\n]*\\n  file: [^\\n]*\\n"
                        "  privileged: reads the true shot time and force\\n")))
      << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\\npolicy +fact_probe +ABI 2[^\\n]*\\n[^\\n]*\\n  file: [^\\n]*\\n\\n")))
      << r.out;
}

TEST(Cli, RolloutWritesTimeseriesWithTheIssueColumnsAndTheResolvedScenario) {
  ScratchDir dir("rollout");
  const std::string out = dir / "run";
  const CliRun r = recoil_cli("rollout " + shipped_scenario() + " --out " + quote(out) +
                           " --set scenario.envs=4 --set timing.episode_steps=120");
  EXPECT_EXIT_CODE(r, 0);
  EXPECT_CONTAINS(r.out, "4 episodes");
  const std::string csv = recoil::test::read_file(out + "/timeseries.csv");
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "env,episode,step,t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,u_thrust,u_wx,u_wy,trigger,fd_x,fd_y,fd_z,"
            "rotor_1,rotor_2,rotor_3,rotor_4");
  std::string first;
  std::getline(lines, first);
  EXPECT_EQ(first.rfind("0,0,0,0,", 0), 0u) << first;  // env 0, episode 0, step 0, t = 0
  size_t rows = 1;
  for (std::string line; std::getline(lines, line);) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 27) << line;
  }
  EXPECT_EQ(rows, 4u * 120u);

  // scenario.toml: the resolved configuration, defaults included, readable as a scenario.
  const std::string resolved_file = out + "/scenario.toml";
  const toml::table resolved = toml::parse_file(resolved_file);
  EXPECT_EQ(resolved["scenario"]["envs"].value_or(int64_t{0}), 4);
  EXPECT_EQ(resolved["timing"]["episode_steps"].value_or(int64_t{0}), 120);
  EXPECT_DOUBLE_EQ(resolved["airframe"]["gravity_m_s2"].value_or(0.0), 9.81);  // a default
  EXPECT_TRUE(resolved["disturbance"]["config"]["duration_jitter"].is_number());  // a plugin default
  EXPECT_TRUE(resolved["controller"]["config"].is_table());
  EXPECT_TRUE(resolved["policy"]["config"].is_table());
  const recoil::Scenario again = recoil::load_scenario(resolved_file);
  EXPECT_EQ(again.num_envs, 4u);
  // Nothing else is left in the folder.
  auto names = files_in(out);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"columns.md", "provenance.toml", "replay.html", "scenario.toml", "timeseries.csv"}));
}

void expect_no_results(const std::string& out) {
  EXPECT_FALSE(fs::exists(out + "/timeseries.csv"));
  EXPECT_FALSE(fs::exists(out + "/scenario.toml"));
  for (const auto& name : files_in(out)) ADD_FAILURE() << "left behind: " << out << "/" << name;
}

TEST(Cli, RolloutWithAMissingPluginFailsAndWritesNothing) {
  ScratchDir dir("rollout");
  const std::string out = dir / "run";
  const CliRun r = recoil_cli("rollout " + shipped_scenario() + " --out " + quote(out) + " --set policy.plugin=nope");
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, "no policy plugin named 'nope'");
  expect_one_line_errors(r, "rollout");
  expect_no_results(out);
}

TEST(Cli, RolloutWhoseDisturbanceThrowsMidRunFailsAndLeavesNoTimeseries) {
  ScratchDir dir("rollout");
  const std::string out = dir / "run";
  const CliRun r = recoil_cli("rollout " + fixture("throws_mid_run.toml") + " --out " + quote(out),
                           recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, "disturbance plugin 'throws'");
  EXPECT_CONTAINS(r.err, "fixture failure in step()");
  expect_one_line_errors(r, "rollout");
  expect_no_results(out);
}

TEST(Cli, RolloutWhosePolicyReturnsNaNFailsAndLeavesNoTimeseries) {
  ScratchDir dir("rollout");
  const std::string out = dir / "run";
  const CliRun r = recoil_cli("rollout " + fixture("fixture_hover.toml") + " --out " + quote(out) +
                               " --set " + quote("policy.plugin=\"nan\"") +  // quoted: a bare nan is the TOML float
                               " --set policy.config.nan_at_s=0.2 --set policy.config.env=1",
                           recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_CONTAINS(r.err, "policy plugin 'nan': returned a non-finite action for env 1");
  expect_no_results(out);
}

TEST(Cli, DivergentScenarioIsReportedPerEnvironmentWithExitCode3) {
  ScratchDir dir("rollout");
  const CliRun r = recoil_cli("rollout " + fixture("runaway.toml") + " --out " + quote(dir / "run"),
                           recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(r, 3);
  for (int env = 0; env < 3; ++env)
    EXPECT_TRUE(std::regex_search(r.err, std::regex("env " + std::to_string(env) + " episode 0 diverged at t = [0-9.]+ s \\(.*\\|w\\| = ")))
        << "env " << env << ":\n"
        << r.err;
  EXPECT_CONTAINS(r.err, "3 episodes diverged");
}

TEST(Cli, EvalOfADivergingScenarioKeepsItsResultsAndExitsWith3LikeRollout) {
  ScratchDir dir("eval");
  const std::string out = dir / "eval";
  const CliRun r = recoil_cli("eval " + fixture("runaway.toml") + " --policy zero=plugin:zero --episodes 2 --no-plots --out " +
                                  quote(out),
                              recoil::test::fixture_plugin_dir());
  EXPECT_EXIT_CODE(r, 3);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("recoil eval: policy 'zero': episode 0 diverged at t = [0-9.]+ s \\(.*\\|w\\| = ")))
      << r.err;
  EXPECT_CONTAINS(r.err, "episode 1 diverged");
  EXPECT_CONTAINS(r.err, "2 episodes diverged");
  EXPECT_TRUE(fs::exists(out + "/metrics.csv"));  // the results stay, as rollout keeps its trajectories
  EXPECT_TRUE(fs::exists(out + "/episodes.csv"));
}

TEST(Cli, EvalRefusesDuplicatePolicyNamesAndTrainLogsOfNoPolicyBeforeAnyWork) {
  ScratchDir dir("eval");
  const std::string out = dir / "eval";
  const std::string base = "eval " + shipped_scenario() + " --episodes 1 --no-plots --out " + quote(out);
  const CliRun twice = recoil_cli(base + " --policy a=plugin:position_hold --policy a=plugin:position_hold");
  EXPECT_EXIT_CODE(twice, 1);
  EXPECT_CONTAINS(twice.err, "recoil eval: error: --policy a: two policies of that name");
  ScratchDir logs("logs");
  const std::string good_log = recoil::test::source_path("scenarios/policies/it_policy_train_log.csv");
  const CliRun unknown = recoil_cli(base + " --policy a=plugin:position_hold --train-log b=" + quote(good_log));
  EXPECT_EXIT_CODE(unknown, 1);
  EXPECT_CONTAINS(unknown.err, "--train-log b=" + good_log + ": no --policy named 'b' (policies: a)");
  expect_one_line_errors(unknown, "eval");
  for (const auto& name : files_in(out)) ADD_FAILURE() << "left behind: " << name;
}

TEST(Cli, EvalChecksTrainLogsBeforeTheEvaluationAndAFigureThatFailsKeepsTheResults) {
  ScratchDir dir("eval");
  const std::string out = dir / "eval";
  const std::string base = "eval " + shipped_scenario() + " --episodes 1 --out " + quote(out) +
                           " --policy a=plugin:position_hold --train-log a=";
  const CliRun missing = recoil_cli(base + quote(dir / "absent.csv"));
  EXPECT_EXIT_CODE(missing, 1);
  EXPECT_CONTAINS(missing.err, "absent.csv: no such file");
  EXPECT_EQ(missing.err.find("eval: a, 1 episodes"), std::string::npos) << "evaluated before checking: " << missing.err;
  recoil::test::write_file(dir / "garbage.csv", "this is not,a train log\n1,2\n");
  const CliRun garbage = recoil_cli(base + quote(dir / "garbage.csv"));
  EXPECT_EXIT_CODE(garbage, 1);
  EXPECT_CONTAINS(garbage.err, "not a train_log.csv (no column 'samples')");
  recoil::test::write_file(dir / "bad_row.csv", "epoch,samples,mean_return\n1,2048,oops\n");
  const CliRun bad_row = recoil_cli(base + quote(dir / "bad_row.csv"));
  EXPECT_EXIT_CODE(bad_row, 1);
  EXPECT_CONTAINS(bad_row.err, "line 2: mean_return 'oops' is not a number");
  EXPECT_TRUE(files_in(out).empty());
  // A figure that cannot be drawn (here: no gnuplot on the PATH) is a warning: the results stay, no PNG is left.
  const CliRun no_gnuplot = recoil_cli("eval " + shipped_scenario() + " --episodes 1 --out " + quote(out) +
                                           " --policy a=plugin:position_hold",
                                       "", "PATH=/nonexistent");
  EXPECT_EXIT_CODE(no_gnuplot, 0);
  EXPECT_CONTAINS(no_gnuplot.err, "recoil eval: warning: no figures: gnuplot failed");
  for (const char* file : {"metrics.csv", "episodes.csv", "timeseries.csv", "report.md"})
    EXPECT_TRUE(fs::exists(out + "/" + file)) << file;
  for (const auto& name : files_in(out)) EXPECT_FALSE(name.ends_with(".png")) << "left behind: " << name;
}

TEST(Cli, SetThatMakesTheShippedScenarioBlowUpExitsWith3) {
  // A 100 kN, 50 ms shot on 3.1 kg: 1600 m/s, past the 1000 m/s runaway limit.
  ScratchDir dir("rollout");
  const CliRun r = recoil_cli("rollout " + shipped_scenario() + " --out " + quote(dir / "run") +
                           " --set scenario.envs=2 --set timing.episode_steps=200 --set shot.fire_time_min_s=0.5"
                           " --set shot.fire_time_max_s=1.0 --set reward.max_error_m=1e6"
                           " --set disturbance.config.peak_force_min_n=-1e5"
                           " --set disturbance.config.peak_force_max_n=-1e5 --set disturbance.config.duration_s=0.05");
  EXPECT_EXIT_CODE(r, 3);
  EXPECT_CONTAINS(r.err, "env 0 episode 0 diverged");
  EXPECT_CONTAINS(r.err, "env 1 episode 0 diverged");
}

TEST(Cli, BenchRunsAndPrintsTheThreeRates) {
  const CliRun r = recoil_cli("bench --envs 64 --steps 20");
  EXPECT_EXIT_CODE(r, 0);
  const std::string number = " +[0-9.]+e[+-][0-9]+ +[0-9.]+";
  EXPECT_TRUE(std::regex_search(r.out, std::regex("whole stack[^\\n]*" + number))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("raw Bullet[^\\n]*" + number))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("plain Eigen[^\\n]*" + number))) << r.out;
  EXPECT_CONTAINS(r.out, "64 environments");
  // Each plugin alone, with its cost per environment.
  for (const char* plugin : {"disturbance plugin 'recoil_impulse'", "trigger plugin 'pulse'",
                             "controller plugin 'rate_pid'", "policy plugin 'position_hold'"})
    EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string(plugin) + " +[0-9]+\\.[0-9]{2}\n"))) << plugin << "\n" << r.out;
}

TEST(Cli, UsageErrorsExitNonZeroWithoutCrashing) {
  const CliRun none = recoil_cli("");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.exit_code, -1);
  const CliRun missing = recoil_cli("rollout /nonexistent/x.toml --out /nonexistent/out");
  EXPECT_EXIT_CODE(missing, 1);
  EXPECT_CONTAINS(missing.err, "/nonexistent/x.toml: cannot open scenario file");
  const CliRun bad_set = recoil_cli("validate " + shipped_scenario() + " --set nokey");
  EXPECT_EXIT_CODE(bad_set, 1);
  EXPECT_CONTAINS(bad_set.err, "expected key=value");
}

TEST(Cli, ABadEpisodeCountIsAOneLineErrorAboutEpisodes) {
  // -1 was a CLI11 message and exit 104; 0 blamed scenario.envs.
  for (const char* count : {"-1", "0", "x", "10001"}) {
    const CliRun r = recoil_cli("eval " + shipped_scenario() + " --policy a=plugin:position_hold --no-plots --episodes " + count);
    EXPECT_EXIT_CODE(r, 1);
    expect_one_line_errors(r, "eval");
    EXPECT_CONTAINS(r.err, "--episodes");
    EXPECT_EQ(r.err.find("scenario.envs"), std::string::npos) << r.err;
  }
  const CliRun unknown = recoil_cli("rollout --no-such-flag");
  EXPECT_EXIT_CODE(unknown, 1);
  expect_one_line_errors(unknown, "rollout");
  const CliRun help = recoil_cli("eval --help");
  EXPECT_EXIT_CODE(help, 0);
}

}  // namespace
