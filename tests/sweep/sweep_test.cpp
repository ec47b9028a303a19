// Sweep files: expansion of the grid, sharding, skipping finished jobs.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "recoil/pipeline/sweep.hpp"
#include "test_support.hpp"

namespace {

std::string write(const recoil::test::ScratchDir& dir, const std::string& name, const std::string& text) {
  const std::string path = (dir.path() / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* const kTable3Like =
    "[sweep]\nname = \"t3\"\ntrain_scenario = \"train.toml\"\neval_scenario = \"paper.toml\"\n"
    "[[sweep.axis]]\nkey = \"observation.history_steps\"\nvalues = [0, 10, 50]\nlabels = [\"H0\", \"H10\", \"H50\"]\n"
    "[[sweep.axis]]\nkey = \"shot.lead_time_s\"\nvalues = [0.1, 0.5, 1.0, 2.0]\n"
    "[[sweep.axis]]\nkey = \"seed\"\nvalues = [1, 2, 3]\n";

TEST(Sweep, ExpandsEveryCombinationWithTheFirstAxisSlowest) {
  recoil::test::ScratchDir dir("sweep");
  const auto sweep = recoil::pipeline::load_sweep(write(dir, "t3.toml", kTable3Like));
  const auto jobs = recoil::pipeline::expand_sweep(sweep);
  ASSERT_EQ(jobs.size(), 36u);
  EXPECT_EQ(jobs[0].id, "H0_shot.lead_time_s=0.1_seed1");
  EXPECT_EQ(jobs[1].id, "H0_shot.lead_time_s=0.1_seed2");
  EXPECT_EQ(jobs[35].id, "H50_shot.lead_time_s=2_seed3");
  EXPECT_EQ(jobs[35].seed, 3u);
  ASSERT_EQ(jobs[35].overrides.size(), 2u);
  EXPECT_EQ(jobs[35].overrides[0], "observation.history_steps=50");
  EXPECT_EQ(jobs[35].overrides[1], "shot.lead_time_s=2");
  EXPECT_EQ(jobs[35].train_scenario, (dir.path() / "train.toml").string());
  std::set<std::string> ids;
  for (const auto& job : jobs) ids.insert(job.id);
  EXPECT_EQ(ids.size(), 36u) << "folder names must be unique";
}

TEST(Sweep, ScenarioAxisChoosesTheTrainingFileAndLabelsTheJob) {
  recoil::test::ScratchDir dir("sweep");
  const auto sweep = recoil::pipeline::load_sweep(write(dir, "t2.toml",
      "[sweep]\neval_scenario = \"paper.toml\"\n[[sweep.axis]]\nkey = \"scenario\"\n"
      "values = [\"a.toml\", \"b.toml\"]\nlabels = [\"Nominal\", \"IT-Policy\"]\n"
      "[[sweep.axis]]\nkey = \"seed\"\nvalues = [4, 5]\n"));
  const auto jobs = recoil::pipeline::expand_sweep(sweep);
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[2].id, "IT-Policy_seed4");
  EXPECT_EQ(jobs[2].train_scenario, (dir.path() / "b.toml").string());
  EXPECT_TRUE(jobs[2].overrides.empty());
}

TEST(Sweep, TrainOverridesReachEveryJobsTrainingOnly) {
  recoil::test::ScratchDir dir("sweep");
  const auto sweep = recoil::pipeline::load_sweep(write(dir, "t.toml",
      "[sweep]\ntrain_scenario = \"train.toml\"\neval_scenario = \"paper.toml\"\n"
      "train_overrides = [\"train.epochs=300\", \"train.hidden_sizes=[64, 64]\"]\n"
      "[[sweep.axis]]\nkey = \"shot.lead_time_s\"\nvalues = [0.1, 0.5]\n"));
  const auto jobs = recoil::pipeline::expand_sweep(sweep);
  ASSERT_EQ(jobs.size(), 2u);
  for (const auto& job : jobs) {
    ASSERT_EQ(job.train_overrides.size(), 2u);
    EXPECT_EQ(job.train_overrides[1], "train.hidden_sizes=[64, 64]");
    ASSERT_EQ(job.overrides.size(), 1u) << "the axes' overrides stay apart: they reach the evaluation too";
  }
  try {
    recoil::pipeline::load_sweep(write(dir, "bad.toml",
        "[sweep]\ntrain_scenario = \"t.toml\"\neval_scenario = \"p.toml\"\ntrain_overrides = [\"train.epochs\"]\n"
        "[[sweep.axis]]\nkey = \"seed\"\nvalues = [1]\n"));
    FAIL() << "accepted an override without '='";
  } catch (const recoil::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("'train.epochs' is not key=value"), std::string::npos) << e.what();
  }
}

// A population inside a job trains its members one at a time on the job's
// threads; before, each of sweep.parallel jobs ran cores / threads members.
// The sweep file's train_overrides come after, so they may set it.
TEST(Sweep, AJobsTrainingRunsAPopulationsMembersOneAtATimeUnlessTheSweepFileSaysOtherwise) {
  recoil::test::ScratchDir dir("sweep");
  const auto sweep = recoil::pipeline::load_sweep(write(dir, "t.toml",
      "[sweep]\ntrain_scenario = \"train.toml\"\neval_scenario = \"paper.toml\"\nthreads_per_job = 2\n"
      "train_overrides = [\"train.population_parallel=3\"]\n"
      "[[sweep.axis]]\nkey = \"seed\"\nvalues = [1]\n"));
  const auto jobs = recoil::pipeline::expand_sweep(sweep);
  ASSERT_EQ(jobs.size(), 1u);
  const auto steps = recoil::pipeline::job_steps(sweep, jobs[0], (dir.path() / "job").string(), "recoil");
  ASSERT_EQ(steps.size(), 2u);
  const std::vector<std::string>& argv = steps[0].argv;
  const auto at = [&](const std::string& value) { return std::find(argv.begin(), argv.end(), value) - argv.begin(); };
  ASSERT_LT(at("scenario.threads=2"), static_cast<long>(argv.size()));
  ASSERT_LT(at("train.population_parallel=1"), static_cast<long>(argv.size()));
  EXPECT_EQ(argv[at("train.population_parallel=1") - 1], "--set");
  EXPECT_LT(at("train.population_parallel=1"), at("train.population_parallel=3")) << "the sweep file's value must win";
  const std::vector<std::string>& eval = steps[1].argv;
  EXPECT_EQ(std::find(eval.begin(), eval.end(), "train.population_parallel=1"), eval.end());
}

TEST(Sweep, ShardsAreDisjointAndCoverEveryJob) {
  recoil::test::ScratchDir dir("sweep");
  const auto jobs = recoil::pipeline::expand_sweep(recoil::pipeline::load_sweep(write(dir, "t3.toml", kTable3Like)));
  std::multiset<uint32_t> seen;
  for (uint32_t i = 0; i < 5; ++i)
    for (const auto& job : recoil::pipeline::shard(jobs, i, 5)) seen.insert(job.index);
  EXPECT_EQ(seen.size(), jobs.size());
  for (uint32_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(seen.count(i), 1u);
  EXPECT_EQ(recoil::pipeline::shard(jobs, 7, 36).size(), 1u);
  EXPECT_EQ(recoil::pipeline::shard(jobs, 7, 36)[0].index, 7u);
}

TEST(Sweep, ParseShardAcceptsIOfNAndRefusesTheRest) {
  EXPECT_EQ(recoil::pipeline::parse_shard("3/30"), std::make_pair(3u, 30u));
  for (const char* bad : {"30/30", "3", "a/3", "3/0", "-1/3", "1/3x"}) EXPECT_THROW(recoil::pipeline::parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Sweep, AJobWithADoneMarkerIsSkipped) {
  recoil::test::ScratchDir dir("sweep");
  const auto jobs = recoil::pipeline::expand_sweep(recoil::pipeline::load_sweep(write(dir, "t3.toml", kTable3Like)));
  const std::string out = dir.path().string();
  EXPECT_FALSE(recoil::pipeline::job_done(out, jobs[4]));
  std::filesystem::create_directories(dir.path() / jobs[4].id / "train");  // started, not finished
  EXPECT_FALSE(recoil::pipeline::job_done(out, jobs[4]));
  std::ofstream(dir.path() / jobs[4].id / "DONE") << "ok\n";
  EXPECT_TRUE(recoil::pipeline::job_done(out, jobs[4]));
  EXPECT_FALSE(recoil::pipeline::job_done(out, jobs[5]));
}

TEST(Sweep, BadFilesNameTheProblem) {
  recoil::test::ScratchDir dir("sweep");
  try {
    recoil::pipeline::load_sweep(write(dir, "bad.toml", "[sweep]\neval_scenario = \"p.toml\"\nparalel = 2\n"));
    FAIL() << "accepted a sweep without axes and with a misspelt key";
  } catch (const recoil::ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("did you mean 'parallel'"), std::string::npos) << m;
    EXPECT_NE(m.find("at least one [[sweep.axis]]"), std::string::npos) << m;
  }
}

// Six axes of ten values: a million jobs, said by the reader instead of
// expanded until memory runs out (the fuzz tests drive the same reader).
TEST(Sweep, AGridOfMoreThan100000JobsIsRefusedBeforeItIsExpanded) {
  std::string text = "[sweep]\ntrain_scenario = \"t.toml\"\neval_scenario = \"e.toml\"\n";
  for (int axis = 0; axis < 6; ++axis)
    text += "[[sweep.axis]]\nkey = \"k" + std::to_string(axis) + "\"\nvalues = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n";
  try {
    recoil::pipeline::parse_sweep(text, "big.toml");
    FAIL() << "a sweep of a million jobs was accepted";
  } catch (const recoil::ScenarioError& e) {
    EXPECT_EQ(e.messages().at(0), "big.toml: sweep.axis: more than 100000 jobs (the product of the axes' value counts)");
  }
  // Five axes: 100 000 jobs, the most there may be.
  text.resize(text.rfind("[[sweep.axis]]"));
  EXPECT_EQ(recoil::pipeline::expand_sweep(recoil::pipeline::parse_sweep(text, "big.toml")).size(), 100000u);
}

}  // namespace
