// The aim metrics of a real flight against hand values: the airframe turns to
// a scripted heading and holds it level at the set point (the hover_hold test
// controller's yaw loop), so at the shot body x = (cos ψ, sin ψ, 0) exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "test_support.hpp"

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string write_scenario(const recoil::test::ScratchDir& dir, const std::string& aim) {
  const std::string path = (dir.path() / "aim.toml").string();
  // Fire at 4 s: the yaw loop (critically damped at 4 rad/s) has settled to
  // ~1e-6 of the turn. No recoil (disturbance none): the airframe stays put.
  std::ofstream(path) << "[scenario]\nseed = 3\n[timing]\nepisode_steps = 500\n"
                         "[shot]\nfire_time_min_s = 4.0\nfire_time_max_s = 4.2\n"
                         "[disturbance]\nplugin = \"none\"\n[trigger]\nplugin = \"none\"\n"
                         "[controller]\nplugin = \"hover_hold\"\n[controller.config]\nhold_yaw = true\n"
                         "yaw_target_deg = 30.0\n[reward]\nmax_error_m = 100.0\n"
                      << aim;
  return path;
}

// The test policy "zero" (no action) on `episodes` episodes of the scenario file.
recoil::PolicyEvaluation fly(const std::string& file, uint32_t episodes, recoil::PluginRegistry& registry) {
  const recoil::pipeline::ScenarioSource source(file, {});
  const auto choice = recoil::pipeline::parse_policy_choice("zero=plugin:zero");
  return recoil::evaluate_policy(source.for_policy(choice, episodes), choice.name, {}, &registry);
}

TEST(AimFlight, AHeldHeadingOf30DegreesIsThatAzimuthAndMissesBy10Tan30) {
  recoil::test::ScratchDir dir("aim");
  auto registry = recoil::test::registry();
  const auto run = fly(write_scenario(dir, ""), 3, registry);
  ASSERT_EQ(run.episodes.size(), 3u);
  for (const auto& m : run.episodes) {
    EXPECT_NEAR(m.aim_error_deg, 30.0, 1e-3);
    EXPECT_NEAR(m.aim_azimuth_deg, 30.0, 1e-3);
    EXPECT_NEAR(m.aim_elevation_deg, 0.0, 1e-6);
    EXPECT_NEAR(m.miss_m, 10.0 * std::tan(30 / kDeg), 1e-3);  // 5.774 m
  }
}

TEST(AimFlight, AnAimAboveAndBesideTheHeadingCombinesBoth) {
  // Aim (1, 0, 0.1) over 25 m: cos θ = cos 30° / sqrt(1.01); elevation −atan 0.1.
  recoil::test::ScratchDir dir("aim");
  auto registry = recoil::test::registry();
  const auto run = fly(write_scenario(dir, "[aim]\ndirection = [1.0, 0.0, 0.1]\ntarget_distance_m = 25.0\n"), 2, registry);
  const double theta = std::acos(std::cos(30 / kDeg) / std::sqrt(1.01));
  // The jet (s cos30, s sin30, 0) meets the plane (x − 25 d)·d = 0 at s = 25 sqrt(1.01) / cos30.
  const double s = 25 * std::sqrt(1.01) / std::cos(30 / kDeg);
  const double target[3] = {25 / std::sqrt(1.01), 0, 2.5 / std::sqrt(1.01)};
  const double miss = std::sqrt(std::pow(s * std::cos(30 / kDeg) - target[0], 2) +
                                std::pow(s * std::sin(30 / kDeg) - target[1], 2) + std::pow(target[2], 2));
  for (const auto& m : run.episodes) {
    EXPECT_NEAR(m.aim_error_deg, theta * kDeg, 1e-3);
    EXPECT_NEAR(m.aim_elevation_deg, -std::atan(0.1) * kDeg, 1e-6);
    EXPECT_NEAR(m.aim_azimuth_deg, 30.0, 1e-3);
    EXPECT_NEAR(m.miss_m, miss, 1e-3);
    EXPECT_NEAR(m.miss_m, 25 * std::tan(theta), 1e-3);  // the same at the set point
  }
}

}  // namespace
