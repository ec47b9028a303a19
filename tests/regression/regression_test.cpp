// Golden results of the shipped scenarios and policies. Each test runs the
// real `recoil` binary as a user would and compares what it wrote with the
// files committed under tests/regression/golden/. A refactor that keeps the
// model and the protocol must keep them; a deliberate change regenerates them
// with tools/update-golden.sh, and the commit says why the numbers moved.
//
// Tolerances, and why (measured: docs/development.md):
// - rollouts with the classical position_hold policy: bit-exact. Our code and
//   Bullet in double precision, no FMA contraction at the default x86-64
//   target, results that do not depend on the thread count: the same binary
//   and libraries give the same bits.
// - anything a trained network flies or trains: float32 libtorch on OpenBLAS.
//   Both pick their kernels per CPU at run time, and another kernel sums in
//   another order: switching OpenBLAS from its AVX2 to its AVX-512 kernels
//   moved the evaluation metrics by up to 3e-6 (relative), and moved the
//   first actions of a 3-epoch training by up to 5 % with its SSE kernels.
//   So these tests pin the kernels (OPENBLAS_CORETYPE=Haswell,
//   ATEN_CPU_CAPABILITY=avx2: any x86-64 CPU with AVX2) and are bit-exact on
//   this machine; the relative tolerance of 1e-5 is a margin for another
//   libm or library build, not for another kernel.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "golden_table.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace recoil::regression;
using recoil::test::ScratchDir;

bool updating() {
  const char* v = std::getenv("RECOIL_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

fs::path golden_dir() { return fs::path(RECOIL_TEST_SOURCE_DIR) / "tests/regression/golden"; }
std::string quote(const std::string& s) { return "'" + s + "'"; }
std::string source(const std::string& relative) { return quote(recoil::test::source_path(relative)); }

// The kernels of OpenBLAS and of libtorch's CPU dispatch, pinned so that a
// network sums in the same order on every x86-64 CPU with AVX2 (see the top).
const char* const kPinnedKernels = "OPENBLAS_CORETYPE=Haswell ATEN_CPU_CAPABILITY=avx2";

// Runs `recoil <args>` in `dir`; the test fails on a non-zero exit.
void recoil_cli(const std::string& args, const fs::path& dir) {
  const std::string command = "cd " + quote(dir.string()) + " && RECOIL_PLUGIN_PATH= " + kPinnedKernels + " " +
                              quote(RECOIL_TEST_BINARY) +
                              " " + args + " >" + quote((dir / "stdout").string()) + " 2>" +
                              quote((dir / "stderr").string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "recoil " << args << "\nexit status " << status << "\nstderr:\n"
      << recoil::test::read_file(dir / "stderr");
}

Table read_table(const fs::path& file) {
  if (!fs::exists(file)) throw std::runtime_error(file.string() + ": missing");
  return parse_csv(recoil::test::read_file(file), file.string());
}

Table select_columns(const Table& t, const std::vector<std::string>& names);

// Compares `measured` with golden/<name>, or (RECOIL_UPDATE_GOLDEN=1) writes
// it there; ignored columns (timings) are left out of both, so that an update
// diff shows only what moved.
void expect_golden_table(const std::string& name, const Table& measured, const std::vector<std::string>& keys,
                         const ToleranceRules& rules) {
  std::vector<std::string> kept;
  for (const auto& c : measured.columns)
    if (!rules(c).ignore) kept.push_back(c);
  const Table actual = select_columns(measured, kept);
  const fs::path golden = golden_dir() / name;
  if (updating()) {
    std::ofstream(golden) << to_csv(actual);
    std::printf("regression: wrote %s (%zu rows)\n", golden.c_str(), actual.rows.size());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing: tools/update-golden.sh writes it";
  const Comparison c = compare_tables(read_table(golden), actual, keys, rules);
  EXPECT_TRUE(c.ok()) << c.report(name);
  if (c.ok()) std::printf("%s", c.report(name).c_str());
}

void expect_golden_text(const std::string& name, const std::string& actual) {
  const fs::path golden = golden_dir() / name;
  if (updating()) {
    std::ofstream(golden) << actual;
    std::printf("regression: wrote %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing: tools/update-golden.sh writes it";
  const std::string expected = recoil::test::read_file(golden);
  if (expected == actual) return;
  // A line diff: what was there and is gone, what is new.
  auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  };
  const auto g = lines(expected), a = lines(actual);
  const std::multiset<std::string> gs(g.begin(), g.end()), as(a.begin(), a.end());
  std::ostringstream report;
  report << name << ": differs from the golden file\n";
  for (const auto& line : g)
    if (!as.count(line)) report << "  - " << line << "\n";
  for (const auto& line : a)
    if (!gs.count(line)) report << "  + " << line << "\n";
  if (report.str().find("\n  ") == std::string::npos) report << "  the same lines in another order\n";
  ADD_FAILURE() << report.str();
}

Table select_columns(const Table& t, const std::vector<std::string>& names) {
  Table out;
  out.columns = names;
  std::vector<int> index;
  for (const auto& n : names) {
    index.push_back(t.column(n));
    if (index.back() < 0) throw std::runtime_error("no column '" + n + "'");
  }
  for (const auto& row : t.rows) {
    std::vector<std::string> cells;
    for (int i : index) cells.push_back(row[i]);
    out.rows.push_back(cells);
  }
  return out;
}

// A digest of a rollout's timeseries.csv: every environment's last row, every
// 50th step of the first and the last environment, and the hash of the file.
void expect_rollout_digest(const std::string& name, const fs::path& out_dir) {
  const std::string text = recoil::test::read_file(out_dir / "timeseries.csv");
  const Table t = parse_csv(text, (out_dir / "timeseries.csv").string());
  const int env = t.column("env"), step = t.column("step");
  ASSERT_GE(env, 0);
  ASSERT_GE(step, 0);
  ASSERT_FALSE(t.rows.empty());
  std::map<std::string, size_t> last_row;
  std::string last_env = t.rows.back()[env];
  for (size_t r = 0; r < t.rows.size(); ++r) last_row[t.rows[r][env]] = r;
  std::set<size_t> picked;
  for (const auto& [e, r] : last_row) picked.insert(r);
  for (size_t r = 0; r < t.rows.size(); ++r)
    if ((t.rows[r][env] == "0" || t.rows[r][env] == last_env) && std::stoul(t.rows[r][step]) % 50 == 0) picked.insert(r);
  Table digest;
  digest.columns = t.columns;
  for (size_t r : picked) digest.rows.push_back(t.rows[r]);

  ToleranceRules exact;  // bit-exact: see the top of this file
  expect_golden_table(name + ".csv", digest, {"env", "episode", "step"}, exact);

  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  Table summary;
  summary.columns = {"file", "rows", "bytes", "fnv1a64"};
  summary.rows.push_back({"timeseries.csv", std::to_string(t.rows.size()), std::to_string(text.size()), hash});
  expect_golden_table(name + ".hash.csv", summary, {"file"}, exact);
}

// The pinned kernels need AVX2; without it the network tests would die of an
// illegal instruction, so say it plainly instead.
TEST(RegressionMachine, HasTheAvx2KernelsTheGoldenNetworkResultsArePinnedTo) {
  EXPECT_TRUE(__builtin_cpu_supports("avx2")) << "the golden network results are pinned to AVX2 kernels ("
                                               << kPinnedKernels << ")";
}

struct RolloutCase {
  std::string name, scenario, overrides;
};
void PrintTo(const RolloutCase& c, std::ostream* os) { *os << c.scenario << ' ' << c.overrides; }

class ShippedScenarioRollout : public ::testing::TestWithParam<RolloutCase> {};

TEST_P(ShippedScenarioRollout, TrajectoryDigestMatchesGolden) {
  const RolloutCase& c = GetParam();
  ScratchDir dir("rollout");
  recoil_cli("rollout " + source(c.scenario) + " --out out " + c.overrides, dir.path());
  if (HasFatalFailure()) return;
  expect_rollout_digest("rollout_" + c.name, dir.path() / "out");
}

// Every scenario of scenarios/ a user can run, flown by the classical
// position_hold policy. The training scenarios fly 16 environments (of 256)
// to keep the digest small; their streams are the same per environment.
INSTANTIATE_TEST_SUITE_P(
    Shipped, ShippedScenarioRollout,
    ::testing::Values(
        RolloutCase{"hover_one_shot", "scenarios/hover_one_shot.toml", ""},
        RolloutCase{"paper", "scenarios/paper.toml", "--set policy.plugin=position_hold --set scenario.envs=8"},
        RolloutCase{"train_nominal", "scenarios/train_nominal.toml", "--set scenario.envs=16"},
        RolloutCase{"train_i_policy", "scenarios/train_i_policy.toml", "--set scenario.envs=16"},
        RolloutCase{"train_it_policy", "scenarios/train_it_policy.toml", "--set scenario.envs=16"}),
    [](const auto& info) { return info.param.name; });

// A trained network flies: float32 libtorch on OpenBLAS (see the top).
// Counts are exact; the continuous metrics get the tolerance measured across
// OpenBLAS kernels, with a margin (docs/development.md).
const Tolerance kNetwork{1e-9, 1e-5, false, "float32 libtorch on OpenBLAS, kernels pinned"};

ToleranceRules policy_metric_rules() {
  ToleranceRules rules;
  rules.fallback = kNetwork;
  // The Nominal policy meets the shot level to 1e-6 deg: a relative
  // tolerance means nothing there.
  for (const char* near_zero : {"pitch_at_shot_deg", "pitch_at_shot_deg_std"})
    rules.columns[near_zero] = {1e-5, 1e-5, false, "degrees, often near 0"};
  for (const char* exact : {"policy", "episode", "episodes", "crashed", "not_settled", "steps", "fire_time_s",
                            "shot_time_s", "impulse_body_x_n_s"})
    rules.columns[exact] = {0, 0, false, "a count, or drawn before any network runs: exact"};
  return rules;
}

TEST(MainJob, ShippedPolicyMetricsMatchGolden) {
  ScratchDir dir("run");
  recoil_cli("run " + source("scenarios/paper.toml") + " --out out", dir.path());
  if (HasFatalFailure()) return;
  expect_golden_table("run_metrics.csv", read_table(dir.path() / "out/metrics.csv"), {"policy"},
                      policy_metric_rules());
  expect_golden_table("run_episodes.csv", read_table(dir.path() / "out/episodes.csv"), {"policy", "episode"},
                      policy_metric_rules());
}

// Three epochs of the shipped IT-Policy training (seed 1, one thread, with a
// mean-action evaluation after the last), then the first 50 actions the
// policy it wrote takes on 4 environments.
TEST(ShortTraining, TrainLogAndFirstActionsMatchGolden) {
  ScratchDir dir("train");
  recoil_cli("train " + source("scenarios/train_it_policy.toml") +
                 " --out train --seed 1 --set scenario.threads=1 --set train.epochs=3 --set train.checkpoint_every=3"
                 " --set train.eval_every=3 --set train.eval_episodes=8",
             dir.path());
  if (HasFatalFailure()) return;
  ToleranceRules log_rules;
  log_rules.fallback = kNetwork;
  for (const char* timing : {"wall_s", "sim_s", "inference_s", "update_s"})
    log_rules.columns[timing] = {0, 0, true, "wall-clock time"};
  for (const char* exact : {"epoch", "samples", "episodes"}) log_rules.columns[exact] = {0, 0, false, "a count"};
  expect_golden_table("train_log.csv", read_table(dir.path() / "train/train_log.csv"), {"epoch"}, log_rules);

  recoil_cli("rollout " + source("scenarios/train_it_policy.toml") +
                 " --out fly --set policy.plugin=mlp --set policy.config.file=" + quote((dir.path() / "train/policy.pt").string()) +
                 " --set scenario.envs=4 --set timing.episode_steps=50",
             dir.path());
  if (HasFatalFailure()) return;
  const Table fly = select_columns(read_table(dir.path() / "fly/timeseries.csv"),
                                   {"env", "step", "px", "py", "pz", "u_thrust", "u_wx", "u_wy"});
  ToleranceRules action_rules;
  action_rules.fallback = kNetwork;
  action_rules.columns["env"] = action_rules.columns["step"] = {0, 0, false, "a key"};
  expect_golden_table("train_first_actions.csv", fly, {"env", "step"}, action_rules);
}

// `recoil plugins` of the first-party plugins: names, kinds, ABI, keys,
// defaults and ranges. Folder paths are machine-specific: only file names stay.
TEST(PluginListing, MatchesGolden) {
  ScratchDir dir("plugins");
  recoil_cli("plugins", dir.path());
  if (HasFatalFailure()) return;
  std::string text = recoil::test::read_file(dir.path() / "stdout");
  text = std::regex_replace(text, std::regex("(/[^ \n/]+)+/([^ \n/]+\\.so)"), "$2");
  text = std::regex_replace(text, std::regex(R"((/[^ \n/]+)+/lib/recoil/plugins)"), "<plugins>");
  expect_golden_text("plugins.txt", text);
}

}  // namespace
