// Determinism: the same scenario and seed give byte-identical timeseries.csv,
// run after run and whatever the thread count (per-environment streams).
#include <gtest/gtest.h>

#include <sstream>

#include "recoil/pipeline/rollout.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::read_file;
using recoil::test::ScratchDir;

// The shipped hover-with-one-shot scenario, shortened: 6 environments, two
// 2.5 s episodes each (so resets happen), the shot early, observation noise on.
std::vector<std::string> short_run(int threads, int seed = 1) {
  return {"scenario.envs=6",
          "scenario.episodes=2",
          "scenario.threads=" + std::to_string(threads),
          "scenario.seed=" + std::to_string(seed),
          "timing.episode_steps=250",
          "shot.fire_time_min_s=0.5",
          "shot.fire_time_max_s=1.5",
          "observation.position_noise_m=0.01",
          "observation.body_rate_noise_rad_s=0.01"};
}

std::string rollout_csv(const std::vector<std::string>& overrides, const ScratchDir& dir, const std::string& tag) {
  const recoil::Scenario s =
      recoil::load_scenario(recoil::test::source_path("scenarios/hover_one_shot.toml"), overrides);
  auto registry = recoil::test::registry();
  const std::string out = dir / tag;
  const recoil::RolloutResult r = recoil::run_rollout(s, registry, out, {.progress = false});
  EXPECT_EQ(r.episodes.size(), 12u);
  EXPECT_TRUE(r.diverged.empty());
  return read_file(out + "/timeseries.csv");
}

TEST(Determinism, TwoRolloutsOfOneScenarioGiveByteIdenticalTimeseries) {
  ScratchDir dir("runs");
  const std::string a = rollout_csv(short_run(2), dir, "a");
  const std::string b = rollout_csv(short_run(2), dir, "b");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "timeseries.csv differs between two identical runs";
  EXPECT_EQ(read_file(dir / "a/scenario.toml"), read_file(dir / "b/scenario.toml"));

  // Not vacuous: 6 envs × 2 episodes × 250 rows + header, every shot recorded,
  // and another seed gives another trajectory.
  std::istringstream lines(a);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, recoil::kTimeseriesColumns);
  size_t rows = 0, kicked = 0;
  while (std::getline(lines, line)) {
    ++rows;
    // fd_x is column 21 (0-based).
    size_t start = 0;
    for (int k = 0; k < 21; ++k) start = line.find(',', start) + 1;
    if (std::stod(line.substr(start, line.find(',', start) - start)) != 0.0) ++kicked;
  }
  EXPECT_EQ(rows, 6u * 2u * 250u);
  EXPECT_GE(kicked, 12u);  // at least one step of each episode's shot
  EXPECT_NE(a, rollout_csv(short_run(2, /*seed=*/2), dir, "c"));
}

TEST(Determinism, ThreadCountDoesNotChangeTheTimeseries) {
  ScratchDir dir("runs");
  const std::string one = rollout_csv(short_run(1), dir, "t1");
  const std::string two = rollout_csv(short_run(2), dir, "t2");
  const std::string three = rollout_csv(short_run(3), dir, "t3");  // uneven chunks: 2 + 2 + 2 ... and 6/4 below
  const std::string four = rollout_csv(short_run(4), dir, "t4");
  EXPECT_TRUE(one == two) << "threads = 1 and threads = 2 differ";
  EXPECT_TRUE(one == three) << "threads = 1 and threads = 3 differ";
  EXPECT_TRUE(one == four) << "threads = 1 and threads = 4 differ";
}

}  // namespace
