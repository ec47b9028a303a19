// A mission of several announced shots and a draining water tank
// (docs/scenarios.md "Several shots", docs/model.md §2 "The tank"), against
// closed forms: one shot draws exactly the single shot's numbers of before
// (the draws redone here by hand); a 5-shot episode's warnings rise and its
// shots land at the drawn times; each shot expels impulse / jet speed down to
// an empty tank; the emptied airframe climbs at g (m0 / m − 1) under the
// nominal hover thrust, the controller never told the new mass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::kMaxMissionShots;
using recoil::VecEnv;

constexpr double kInf = INFINITY;
constexpr double kMass = 3.1;  // the default airframe, take-off mass
constexpr double kGravity = 9.81;

recoil::Scenario scenario(const std::string& extra, uint32_t envs = 4, uint64_t seed = 7) {
  return recoil::parse_scenario("[scenario]\nenvs = " + std::to_string(envs) + "\nthreads = 1\nseed = " +
                                    std::to_string(seed) + "\n[policy]\nplugin = \"zero\"\n"
                                    "[reward]\nmax_error_m = 1000.0\n" +
                                    extra,
                                "mission.toml");
}

// A rectangular recoil of peak_n for 10 ms, no spread: an impulse of peak_n × 0.01 N s.
std::string rectangular_shot(double peak_n) {
  return "[disturbance]\nplugin = \"recoil_impulse\"\n[disturbance.config]\npeak_force_min_n = " + std::to_string(peak_n) +
         "\npeak_force_max_n = " + std::to_string(peak_n) + "\nduration_s = 0.01\nduration_jitter = 0.0\n";
}

void step(VecEnv& env) {
  env.act();
  env.step();
  ASSERT_TRUE(env.ended_episodes().empty()) << "an episode ended early";
}

// The draws of the single shot, redone from the streams (kInitialStream = 0,
// kEpisodeVariationStream = 1024): 12 initial-state draws, then fire and δ;
// the variation stream's fault and lead error.
struct SingleShot {
  double fire_s, expected_s, shot_s;
};
SingleShot single_shot_by_hand(uint64_t seed, uint32_t env, double false_alarm, double unannounced) {
  uint64_t rng = recoil::stream_seed(seed, 0, env);
  for (int k = 0; k < 12; ++k) recoil_rng_uniform(&rng);
  const double fire = recoil_rng_range(&rng, 2.0, 6.0);
  const double delta = recoil_rng_range(&rng, -0.05, 0.05);
  uint64_t variation = recoil::stream_seed(seed, 1024, env);
  const double fault = recoil_rng_uniform(&variation);
  const double lead_error = recoil_rng_range(&variation, 0.0, 0.0);
  const bool is_false_alarm = fault < false_alarm;
  const bool is_unannounced = !is_false_alarm && fault < false_alarm + unannounced;
  return {is_unannounced ? kInf : fire, is_unannounced ? kInf : fire + 0.5,
          is_false_alarm ? kInf : fire + 0.5 - delta + lead_error};
}

TEST(Mission, OneShotDrawsExactlyTheSingleShotsScheduleAndAMissionStartsWithIt) {
  auto registry = recoil::test::registry();
  const std::string faults = "false_alarm_probability = 0.25\nunannounced_probability = 0.25\n";
  for (const std::string& shots : {std::string(""), std::string("shots_min = 1\nshots_max = 1\n"),
                                   std::string("shots_min = 5\nshots_max = 5\ngap_min_s = 0.8\n")}) {
    const uint32_t envs = 64;
    VecEnv env(scenario("[shot]\n" + faults + shots, envs), registry);
    env.reset_all();
    const auto& b = env.buffers();
    const bool mission = !shots.empty() && shots.find("shots_min = 5") != std::string::npos;
    EXPECT_EQ(b.mission_fire_time_s.size(), mission ? kMaxMissionShots * envs : 0u);
    for (uint32_t e = 0; e < envs; ++e) {
      const SingleShot hand = single_shot_by_hand(7, e, 0.25, 0.25);
      const double* fire = mission ? &b.mission_fire_time_s[kMaxMissionShots * e] : &b.fire_time_s[e];
      const double* expected = mission ? &b.mission_expected_shot_time_s[kMaxMissionShots * e] : &b.expected_shot_time_s[e];
      const double* landing = mission ? &b.mission_shot_time_s[kMaxMissionShots * e] : &b.shot_time_s[e];
      EXPECT_EQ(fire[0], hand.fire_s) << shots << " env " << e;
      EXPECT_EQ(expected[0], hand.expected_s) << shots << " env " << e;
      EXPECT_EQ(landing[0], hand.shot_s) << shots << " env " << e;
    }
  }
}

TEST(Mission, FiveShotsWarnAndLandAtTheirDrawnTimesWithGapsAtLeastGapMin) {
  auto registry = recoil::test::registry();
  const uint32_t envs = 6;
  const double dt = 0.01;
  VecEnv env(scenario("[timing]\nepisode_steps = 800\n[trigger]\nplugin = \"pulse\"\n[controller]\nplugin = \"hover_hold\"\n"
                      "[shot]\nfire_time_min_s = 0.5\nfire_time_max_s = 1.0\nlead_time_s = 0.3\njitter_s = 0.05\n"
                      "shots_min = 5\nshots_max = 5\ngap_min_s = 0.8\ngap_max_s = 1.2\n" +
                          rectangular_shot(-100.0),
                      envs),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  const std::vector<double> fire(b.mission_fire_time_s), expected(b.mission_expected_shot_time_s),
      landing(b.mission_shot_time_s);
  for (uint32_t e = 0; e < envs; ++e)
    for (uint32_t k = 0; k < kMaxMissionShots; ++k) {
      const size_t i = kMaxMissionShots * e + k;
      ASSERT_TRUE(std::isfinite(fire[i]) && std::isfinite(landing[i])) << "env " << e << " shot " << k;
      EXPECT_NEAR(expected[i] - fire[i], 0.3, 1e-12);
      EXPECT_LE(std::abs(landing[i] - expected[i]), 0.05 + 1e-12);
      if (k > 0) {
        EXPECT_GE(fire[i] - fire[i - 1], 0.8) << "env " << e << " shot " << k;
        EXPECT_LE(fire[i] - fire[i - 1], 1.2) << "env " << e << " shot " << k;
      }
    }
  // The trigger's value at t_n = n dt rises at the first n with t_n >= fire_k;
  // the mean disturbance force of step n (over [t_n, t_n+1)) starts at the
  // step holding the landing.
  std::vector<std::vector<uint32_t>> rises(envs), onsets(envs);
  std::vector<double> previous_trigger(envs, 0.0), previous_force(envs, 0.0);
  for (uint32_t e = 0; e < envs; ++e) previous_trigger[e] = b.trigger[e];
  for (uint32_t n = 0; n + 1 < 800; ++n) {
    step(env);
    for (uint32_t e = 0; e < envs; ++e) {
      if (b.trigger[e] > 0 && previous_trigger[e] == 0) rises[e].push_back(n + 1);
      if (b.step_force_body_n[3 * e] != 0 && previous_force[e] == 0) onsets[e].push_back(n);
      previous_trigger[e] = b.trigger[e];
      previous_force[e] = b.step_force_body_n[3 * e];
    }
  }
  for (uint32_t e = 0; e < envs; ++e) {
    ASSERT_EQ(rises[e].size(), kMaxMissionShots) << "env " << e;
    ASSERT_EQ(onsets[e].size(), kMaxMissionShots) << "env " << e;
    for (uint32_t k = 0; k < kMaxMissionShots; ++k) {
      const size_t i = kMaxMissionShots * e + k;
      EXPECT_EQ(rises[e][k], static_cast<uint32_t>(std::ceil(fire[i] / dt - 1e-9))) << "env " << e << " shot " << k;
      EXPECT_EQ(onsets[e][k], static_cast<uint32_t>(std::floor(landing[i] / dt))) << "env " << e << " shot " << k;
    }
  }
}

TEST(Mission, FaultsAreDrawnPerShot) {
  auto registry = recoil::test::registry();
  const uint32_t envs = 2000;
  VecEnv env(scenario("[shot]\nfalse_alarm_probability = 0.3\nshots_min = 2\nshots_max = 5\ngap_min_s = 0.8\n", envs),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  uint32_t later_shots = 0, false_alarms = 0, counts[kMaxMissionShots + 1] = {};
  for (uint32_t e = 0; e < envs; ++e) {
    uint32_t count = 0;
    for (uint32_t k = 0; k < kMaxMissionShots; ++k) {
      const size_t i = kMaxMissionShots * e + k;
      count += std::isfinite(b.mission_fire_time_s[i]);  // no unannounced shots here: every shot warns
      if (k > 0 && std::isfinite(b.mission_fire_time_s[i])) {
        ++later_shots;
        false_alarms += !std::isfinite(b.mission_shot_time_s[i]);
      }
    }
    ++counts[count];
  }
  // 2..5 shots, each count a quarter of the episodes (5 sigma of a binomial).
  EXPECT_EQ(counts[0] + counts[1], 0u);
  for (uint32_t c = 2; c <= 5; ++c) EXPECT_NEAR(counts[c], envs / 4.0, 5 * std::sqrt(envs * 0.25 * 0.75)) << c;
  EXPECT_NEAR(false_alarms, 0.3 * later_shots, 5 * std::sqrt(later_shots * 0.3 * 0.7));
}

// Text that reads back as the same double.
std::string exact_text(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// Steps until time t_s.
void fly_until(VecEnv& env, double t_s) {
  while (env.buffers().time_s[0] < t_s - 1e-9) step(env);
}

TEST(Tank, EachShotExpelsItsImpulseOverTheJetSpeedDownToAnEmptyTank) {
  // 1000 N for 10 ms = 10 N s per shot at 110 m/s: 0.0909 kg per shot; 0.2 kg
  // of water lasts two shots and a fifth of the third.
  for (int substeps : {1, 3}) {
    auto registry = recoil::test::registry();
    VecEnv env(scenario("[timing]\nphysics_substeps = " + std::to_string(substeps) +
                            "\n[trigger]\nplugin = \"none\"\n[controller]\nplugin = \"hover_hold\"\n"
                            "[shot]\nfire_time_min_s = 0.2\nfire_time_max_s = 0.2\nlead_time_s = 0.1\njitter_s = 0.0\n"
                            "shots_min = 4\nshots_max = 4\ngap_min_s = 0.5\n"
                            "[payload]\nwater_mass_kg = 0.2\njet_speed_m_s = 110.0\n" +
                            rectangular_shot(-1000.0),
                        2),
               registry);
    env.reset_all();
    const auto& b = env.buffers();
    EXPECT_DOUBLE_EQ(b.mass_kg[0], kMass);  // the take-off mass holds the full tank
    EXPECT_DOUBLE_EQ(b.water_mass_kg[0], 0.2);
    const double per_shot_kg = 10.0 / 110.0;
    const double water_after[4] = {0.2 - per_shot_kg, 0.2 - 2 * per_shot_kg, 0.0, 0.0};
    double delivered_n_s[2] = {0.0, 0.0};
    for (int k = 0; k < 4; ++k) {
      // shot k lands at 0.3 + 0.5 k and lasts 10 ms
      while (b.time_s[0] < 0.3 + 0.5 * k + 0.05 - 1e-9) {
        step(env);
        for (uint32_t e = 0; e < 2; ++e) delivered_n_s[e] += b.step_force_body_n[3 * e] * 0.01;
      }
      for (uint32_t e = 0; e < 2; ++e) {
        EXPECT_NEAR(b.water_mass_kg[e], water_after[k], 1e-12) << "substeps " << substeps << " after shot " << k;
        EXPECT_GE(b.water_mass_kg[e], 0.0);
        EXPECT_NEAR(b.mass_kg[e], kMass - (0.2 - water_after[k]), 1e-12) << "after shot " << k;
      }
    }
    EXPECT_EQ(b.water_mass_kg[0], 0.0);  // empty is exactly empty
    // A shot is its water: 0.2 kg at 110 m/s carried 22 N s in all (10, 10, then
    // the 2 N s the rest carried), the fourth shot nothing.
    EXPECT_NEAR(delivered_n_s[0], -22.0, 1e-9) << "substeps " << substeps;
  }
}

TEST(Tank, TheEmptiedAirframeNeedsLessThrustButTheControllerKeepsTheNominalMass) {
  // Three shots of 1 N s empty a tank of 3 / 110 kg by t = 0.9 s; hover_hold
  // keeps the rotors at the nominal hover speed sqrt(m0 g / 4 c_f), so the
  // lighter body climbs at g (m0 / m − 1).
  auto registry = recoil::test::registry();
  const double water_kg = 3.0 / 110.0;
  VecEnv env(scenario("[trigger]\nplugin = \"none\"\n[controller]\nplugin = \"hover_hold\"\n"
                      "[shot]\nfire_time_min_s = 0.1\nfire_time_max_s = 0.1\nlead_time_s = 0.1\njitter_s = 0.0\n"
                      "shots_min = 3\nshots_max = 3\ngap_min_s = 0.3\n"
                      "[payload]\nwater_mass_kg = " + exact_text(water_kg) + "\n" + rectangular_shot(-100.0),
                      1),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  fly_until(env, 1.0);
  EXPECT_NEAR(b.water_mass_kg[0], 0.0, 1e-15);
  const double dry_kg = kMass - water_kg;
  EXPECT_NEAR(b.mass_kg[0], dry_kg, 1e-12);
  EXPECT_DOUBLE_EQ(env.setup().mass_kg, kMass);  // what the controller and the policy were told
  EXPECT_DOUBLE_EQ(env.scenario().airframe.mass_kg, kMass);
  const double v0 = b.velocity_m_s[2];
  fly_until(env, 2.0);
  const double climb_m_s2 = (b.velocity_m_s[2] - v0) / 1.0;
  EXPECT_NEAR(climb_m_s2, kGravity * (kMass / dry_kg - 1.0), 1e-6);
  EXPECT_GT(climb_m_s2, 0.08);  // 0.0871 m/s² at 3.1 kg and 3 / 110 kg of water
}

TEST(Tank, AnEmptyTankKeyAndNoMissionKeysChangeNothing) {
  auto registry = recoil::test::registry();
  const std::string base = rectangular_shot(-1000.0) + "[controller]\nplugin = \"hover_hold\"\n";
  VecEnv plain(scenario(base), registry);
  VecEnv keyed(scenario(base + "[payload]\nwater_mass_kg = 0.0\n[shot]\nshots_min = 1\nshots_max = 1\n"), registry);
  plain.reset_all();
  keyed.reset_all();
  for (int n = 0; n < 700; ++n) {
    plain.act();
    plain.step();
    keyed.act();
    keyed.step();
  }
  EXPECT_EQ(plain.buffers().position_m, keyed.buffers().position_m);
  EXPECT_EQ(plain.buffers().velocity_m_s, keyed.buffers().velocity_m_s);
  EXPECT_EQ(plain.buffers().mass_kg, keyed.buffers().mass_kg);
}

}  // namespace

namespace {

// The one message a scenario is refused with.
std::string refusal(const std::string& text) {
  try {
    recoil::parse_scenario(text, "keys.toml");
  } catch (const recoil::ScenarioError& e) {
    return e.messages().size() == 1 ? e.messages()[0] : "several messages: " + std::string(e.what());
  }
  return "accepted";
}

TEST(MissionKeys, OverlappingWarningsReversedRangesAndATankAsHeavyAsTheAirframeAreRefused) {
  // lead 0.5 + jitter 0.05: a gap of 0.55 s would let shot k land as warning k + 1 opens.
  EXPECT_NE(refusal("[shot]\nshots_max = 2\ngap_min_s = 0.55\n").find("keys.toml:3: shot.gap_min_s: a gap of 0.55 s"),
            std::string::npos);
  EXPECT_EQ(refusal("[shot]\nshots_max = 2\ngap_min_s = 0.551\n"), "accepted");
  EXPECT_EQ(refusal("[shot]\ngap_min_s = 0.1\n"), "accepted");  // one shot: no gap
  EXPECT_NE(refusal("[shot]\nshots_min = 3\nshots_max = 2\n").find("shot.shots_max: must be >= shots_min = 3"),
            std::string::npos);
  EXPECT_NE(refusal("[shot]\nshots_max = 6\n").find("shot.shots_max"), std::string::npos);
  EXPECT_NE(refusal("[shot]\nshots_max = 2\ngap_min_s = 1.0\ngap_max_s = 0.9\n").find("shot.gap_max_s: must be >= gap_min_s"),
            std::string::npos);
  EXPECT_NE(refusal("[payload]\nwater_mass_kg = 3.1\n").find("keys.toml:2: payload.water_mass_kg: 3.1 kg of water"),
            std::string::npos);
  EXPECT_NE(refusal("[payload]\njet_speed_m_s = 0.0\n").find("payload.jet_speed_m_s"), std::string::npos);
  EXPECT_NE(refusal("[payload]\nwater_litres = 1.0\n").find("payload.water_litres"), std::string::npos);
}

TEST(MissionKeys, TheResolvedScenarioNamesTheMissionAndTheTank) {
  const recoil::Scenario s = recoil::parse_scenario("[shot]\nshots_min = 2\nshots_max = 4\n[payload]\nwater_mass_kg = 0.3\n",
                                                    "keys.toml");
  EXPECT_EQ(s.shot.shots_min, 2u);
  EXPECT_EQ(s.shot.shots_max, 4u);
  EXPECT_EQ(s.shot.gap_max_s, 0.8);  // gap_max_s defaults to gap_min_s
  EXPECT_EQ(s.resolved["shot"]["gap_min_s"].value_or(0.0), 0.8);
  EXPECT_EQ(s.resolved["payload"]["water_mass_kg"].value_or(0.0), 0.3);
  EXPECT_EQ(s.resolved["payload"]["jet_speed_m_s"].value_or(0.0), 110.0);
}

}  // namespace

namespace {

TEST(Tank, ASnapshotMidMissionContinuesWithTheScheduleAndTheWaterLeft) {
  auto registry = recoil::test::registry();
  const std::string text = "[trigger]\nplugin = \"pulse\"\n[controller]\nplugin = \"hover_hold\"\n"
                           "[shot]\nfire_time_min_s = 0.2\nfire_time_max_s = 0.6\nlead_time_s = 0.1\njitter_s = 0.02\n"
                           "shots_min = 2\nshots_max = 5\ngap_min_s = 0.3\ngap_max_s = 0.5\n"
                           "[payload]\nwater_mass_kg = 0.25\n" +
                           rectangular_shot(-1000.0);
  // Another seed: only the snapshot can give it the saved schedule and tank.
  VecEnv saved(scenario(text, 3), registry), restored(scenario(text, 3, 99), registry);
  saved.reset_all();
  restored.reset_all();
  for (int n = 0; n < 90; ++n) step(saved);  // between the shots of every environment
  restored.restore(saved.snapshot());
  for (int n = 0; n < 200; ++n) {
    step(saved);
    step(restored);
  }
  EXPECT_EQ(saved.buffers().position_m, restored.buffers().position_m);
  EXPECT_EQ(saved.buffers().water_mass_kg, restored.buffers().water_mass_kg);
  EXPECT_EQ(saved.buffers().mass_kg, restored.buffers().mass_kg);
  EXPECT_LT(saved.buffers().water_mass_kg[0], 0.25);
}

}  // namespace

namespace {

TEST(Mission, APrivilegedPolicyReadsTheNextShotOnceThePreviousIsOver) {
  auto registry = recoil::test::registry();
  VecEnv env(recoil::parse_scenario("[scenario]\nenvs = 3\nthreads = 1\nseed = 5\n[policy]\nplugin = \"privileged_probe\"\n"
                                    "[reward]\nmax_error_m = 1000.0\n[trigger]\nplugin = \"pulse\"\n"
                                    "[controller]\nplugin = \"hover_hold\"\n"
                                    "[shot]\nfire_time_min_s = 0.2\nfire_time_max_s = 0.4\nlead_time_s = 0.2\njitter_s = 0.02\n"
                                    "shots_min = 3\nshots_max = 3\ngap_min_s = 0.5\ngap_max_s = 0.7\n" +
                                        rectangular_shot(-100.0),
                                    "mission.toml"),
             registry);
  env.reset_all();
  const auto& b = env.buffers();
  const std::vector<double> landing(b.mission_shot_time_s);
  for (int n = 0; n < 250; ++n) {
    env.act();  // the privileged batch is made here, at time_s
    for (uint32_t e = 0; e < 3; ++e) {
      const double* shot = &landing[kMaxMissionShots * e];
      const double t = b.time_s[e], duration = b.shot_duration_s[e];
      ASSERT_DOUBLE_EQ(duration, 0.01);
      const double next = t < shot[0] + duration ? shot[0] : t < shot[1] + duration ? shot[1] : shot[2];
      EXPECT_EQ(b.privileged_shot_time_s[e], next) << "env " << e << " at t = " << t;
      // The disturbances' view, as of the last sub-step [t − dt, t): the latest
      // shot landing before t (before the first, the first).
      const double landed = t > shot[2] ? shot[2] : t > shot[1] ? shot[1] : shot[0];
      if (n > 0) {
        EXPECT_EQ(b.shot_time_s[e], landed) << "env " << e << " at t = " << t;
      }
    }
    env.step();
  }
}

}  // namespace
