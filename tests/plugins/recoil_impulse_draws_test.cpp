// disturbance "recoil_impulse": the per-episode draws of the range keys (shot
// count, gaps, nominal duration, profile set) over 10 000 episodes against
// uniform and binomial bounds, the impulse of each drawn shot by closed form,
// episodes without a shot, the draw order of a configuration without the
// range keys, and the settings refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "plugin_checks.hpp"
#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;

// State layout: [peak_n[20], duration_s[20], start_offset_s[20], profile[20], shot_count].
constexpr uint32_t kMaxShots = 20;
constexpr uint32_t kEpisodes = 10000;

std::string library() { return recoil::test::plugin_library("disturbance", "recoil_impulse"); }

double peak_n(PluginFixture& fx, uint32_t env, uint32_t shot) { return fx.state_of(env)[shot]; }
double duration_s(PluginFixture& fx, uint32_t env, uint32_t shot) { return fx.state_of(env)[kMaxShots + shot]; }
double offset_s(PluginFixture& fx, uint32_t env, uint32_t shot) { return fx.state_of(env)[2 * kMaxShots + shot]; }
uint32_t shot_count(PluginFixture& fx, uint32_t env) { return static_cast<uint32_t>(fx.state_of(env)[4 * kMaxShots]); }

// Each environment's impulse along body x over [0, end_s), steps of dt_s.
std::vector<double> impulse_over_episode(PluginFixture& fx, double dt_s, double end_s) {
  std::vector<double> impulse_n_s(fx.num_envs(), 0.0);
  const long steps = static_cast<long>(std::ceil(end_s / dt_s));
  for (long k = 0; k < steps; ++k) {
    std::fill(fx.time_s.begin(), fx.time_s.end(), k * dt_s);
    fx.step(dt_s);
    for (uint32_t env = 0; env < fx.num_envs(); ++env) impulse_n_s[env] += fx.force_body_n[3 * env] * dt_s;
  }
  return impulse_n_s;
}

// 4 standard deviations of a binomial count.
double binomial_bound(double n, double p) { return 4.0 * std::sqrt(n * p * (1.0 - p)); }

// 4 standard errors of the mean of n uniform draws on [lo, hi].
double uniform_mean_bound(double n, double lo, double hi) { return 4.0 * (hi - lo) / std::sqrt(12.0 * n); }

// With nominal_probability p, that share of episodes flies `shots` shots of
// duration_s (jitter 0 here, so exactly 0.01 s) and the rest draws from the
// ranges: 1 to 3 shots of U(0.01, 0.025) s, each equal to 0.01 s with
// probability 0. So an episode is nominal iff it has one shot of exactly
// 0.01 s, and the drawn ones keep the uniform count over 1..3.
TEST(RecoilImpulseDraws, NominalProbabilityIsTheShareOfEpisodesWithoutTheRangeDraws) {
  PluginFixture fx(library(), kEpisodes);
  fx.set("shots", 1);
  fx.set("shots_max", 3);
  fx.set("duration_max_s", 0.025);
  fx.set("duration_jitter", 0.0);
  fx.set("shot_interval_s", 0.03);
  fx.set("nominal_probability", 0.3);
  fx.create();
  std::fill(fx.shot_time_s.begin(), fx.shot_time_s.end(), 0.5);
  fx.reset_all();
  int nominal = 0;
  std::array<int, 4> drawn_counts{};
  for (uint32_t env = 0; env < kEpisodes; ++env) {
    const uint32_t count = shot_count(fx, env);
    ASSERT_GE(count, 1u);
    ASSERT_LE(count, 3u);
    if (count == 1 && duration_s(fx, env, 0) == 0.01) {
      ++nominal;
      continue;
    }
    ++drawn_counts[count];
    for (uint32_t shot = 0; shot < count; ++shot) {
      ASSERT_GT(duration_s(fx, env, shot), 0.01);
      ASSERT_LE(duration_s(fx, env, shot), 0.025);
    }
  }
  EXPECT_NEAR(nominal, 0.3 * kEpisodes, binomial_bound(kEpisodes, 0.3));
  const double drawn = kEpisodes - nominal;
  for (int count = 1; count <= 3; ++count)
    EXPECT_NEAR(drawn_counts[count], drawn / 3.0, binomial_bound(drawn, 1.0 / 3.0)) << count << " shots";

}

TEST(RecoilImpulseDraws, ShotCountIsUniformOverItsRangeAndTheImpulseFollowsIt) {
  PluginFixture fx(library(), kEpisodes);
  fx.set("shots", 0);
  fx.set("shots_max", 3);
  fx.create();
  std::fill(fx.shot_time_s.begin(), fx.shot_time_s.end(), 0.5);
  fx.reset_all();
  std::array<int, 4> histogram{};
  for (uint32_t env = 0; env < kEpisodes; ++env) {
    const uint32_t count = shot_count(fx, env);
    ASSERT_LE(count, 3u);
    ++histogram[count];
    for (uint32_t shot = count; shot < kMaxShots; ++shot) ASSERT_EQ(peak_n(fx, env, shot), 0.0);
  }
  for (int count = 0; count < 4; ++count)
    EXPECT_NEAR(histogram[count], kEpisodes / 4.0, binomial_bound(kEpisodes, 0.25)) << count << " shots";
  // The delivered impulse is the sum of the drawn shots' P d, and it is the fact;
  // an episode of 0 shots gets no force and zero facts.
  const std::vector<double> impulse_n_s = impulse_over_episode(fx, 0.01, 1.5);
  for (uint32_t env = 0; env < kEpisodes; ++env) {
    double expected_n_s = 0.0;
    for (uint32_t shot = 0; shot < shot_count(fx, env); ++shot)
      expected_n_s += peak_n(fx, env, shot) * duration_s(fx, env, shot);
    ASSERT_NEAR(impulse_n_s[env], expected_n_s, 1e-12 * 40.0) << "env " << env;
    ASSERT_NEAR(fx.shot_impulse_body_n_s[3 * env], expected_n_s, 1e-12 * 40.0) << "env " << env;
    ASSERT_EQ(fx.shot_duration_s[env], shot_count(fx, env) ? duration_s(fx, env, 0) : 0.0);
    if (shot_count(fx, env) == 0) {
      ASSERT_EQ(impulse_n_s[env], 0.0);
      ASSERT_EQ(fx.shot_impulse_body_n_s[3 * env], 0.0);
    }
  }
}

// The step skips an interval that starts after the longest burst the
// settings can draw; the longest ones (20 shots at the widest gaps, the
// longest jittered durations) still deliver every shot in full.
TEST(RecoilImpulseDraws, TheLongestBurstsTheSettingsDrawDeliverEveryShot) {
  PluginFixture fx(library(), 2000);
  fx.set("shots", 20);
  fx.set("shot_interval_s", 0.04);
  fx.set("shot_interval_max_s", 0.05);
  fx.set("duration_max_s", 0.025);
  fx.set("duration_jitter", 0.5);
  fx.create();
  std::fill(fx.shot_time_s.begin(), fx.shot_time_s.end(), 0.3);
  fx.reset_all();
  double latest_end_s = 0.0;
  for (uint32_t env = 0; env < fx.num_envs(); ++env) {
    ASSERT_EQ(shot_count(fx, env), 20u);
    latest_end_s = std::max(latest_end_s, offset_s(fx, env, 19) + duration_s(fx, env, 19));
  }
  EXPECT_GT(latest_end_s, 0.9);  // near the bound 19 · 0.05 + 0.0375 = 0.9875 s
  const std::vector<double> impulse_n_s = impulse_over_episode(fx, 0.001, 1.5);
  for (uint32_t env = 0; env < fx.num_envs(); ++env) {
    double expected_n_s = 0.0;
    for (uint32_t shot = 0; shot < 20; ++shot) expected_n_s += peak_n(fx, env, shot) * duration_s(fx, env, shot);
    ASSERT_NEAR(impulse_n_s[env], expected_n_s, 1e-9) << "env " << env;
  }
}

TEST(RecoilImpulseDraws, ZeroShotsGiveNoForceAndZeroFacts) {
  PluginFixture fx(library(), 4);
  fx.set("shots", 0);
  fx.create();
  std::fill(fx.shot_time_s.begin(), fx.shot_time_s.end(), 0.2);
  std::fill(fx.shot_impulse_body_n_s.begin(), fx.shot_impulse_body_n_s.end(), 7.0);
  std::fill(fx.shot_duration_s.begin(), fx.shot_duration_s.end(), 7.0);
  fx.reset_all();
  for (uint32_t env = 0; env < 4; ++env) {
    EXPECT_EQ(shot_count(fx, env), 0u);
    EXPECT_EQ(fx.shot_impulse_body_n_s[3 * env], 0.0);
    EXPECT_EQ(fx.shot_duration_s[env], 0.0);
  }
  for (double time_s : {0.0, 0.19, 0.2, 0.205, 0.4, 1.0}) {
    std::fill(fx.time_s.begin(), fx.time_s.end(), time_s);
    fx.step(0.01);
    for (uint32_t env = 0; env < 4; ++env) {
      EXPECT_EQ(fx.force_body_n[3 * env], 0.0) << time_s;
      EXPECT_EQ(fx.torque_body_nm[3 * env], 0.0) << time_s;
    }
  }
}

TEST(RecoilImpulseDraws, GapsAreUniformInTheirRangeAndShotsLandAtThem) {
  PluginFixture fx(library(), kEpisodes);
  fx.set("shots", 3);
  fx.set("shot_interval_s", 0.2);
  fx.set("shot_interval_max_s", 0.6);
  fx.set("duration_jitter", 0.0);
  fx.create();
  fx.reset_all();
  double gap_sum_s = 0.0;
  int short_gaps = 0;
  for (uint32_t env = 0; env < kEpisodes; ++env) {
    ASSERT_EQ(offset_s(fx, env, 0), 0.0);
    for (uint32_t shot = 1; shot < 3; ++shot) {
      const double gap_s = offset_s(fx, env, shot) - offset_s(fx, env, shot - 1);
      ASSERT_GE(gap_s, 0.2 - 1e-12);
      ASSERT_LE(gap_s, 0.6 + 1e-12);
      ASSERT_GE(gap_s, duration_s(fx, env, shot - 1));  // no overlap
      gap_sum_s += gap_s;
      short_gaps += gap_s < 0.4;
    }
  }
  const double gaps = 2.0 * kEpisodes;
  EXPECT_NEAR(gap_sum_s / gaps, 0.4, uniform_mean_bound(gaps, 0.2, 0.6));
  EXPECT_NEAR(short_gaps, gaps / 2, binomial_bound(gaps, 0.5));
  // Inside each shot's window the force is its peak, between shots 0.
  PluginFixture one(library(), 1);
  one.set("shots", 3);
  one.set("shot_interval_s", 0.2);
  one.set("shot_interval_max_s", 0.6);
  one.create();
  one.reset_all();
  one.shot_time_s[0] = 1.0;
  for (uint32_t shot = 0; shot < 3; ++shot) {
    one.time_s[0] = 1.0 + offset_s(one, 0, shot) + 0.001;
    one.step(0.001);
    EXPECT_NEAR(one.force_body_n[0], peak_n(one, 0, shot), 1e-6) << "shot " << shot;
    one.time_s[0] = 1.0 + offset_s(one, 0, shot) + duration_s(one, 0, shot) + 0.05;
    one.step(0.001);
    EXPECT_EQ(one.force_body_n[0], 0.0) << "after shot " << shot;
  }
}

TEST(RecoilImpulseDraws, NominalDurationIsUniformInItsRangeBeforeTheJitter) {
  for (double jitter : {0.0, 0.05}) {
    PluginFixture fx(library(), kEpisodes);
    fx.set("duration_s", 0.01);
    fx.set("duration_max_s", 0.02);
    fx.set("duration_jitter", jitter);
    fx.create();
    fx.reset_all();
    double sum_s = 0.0;
    int short_ones = 0;
    for (uint32_t env = 0; env < kEpisodes; ++env) {
      const double d = duration_s(fx, env, 0);
      ASSERT_GE(d, 0.01 * (1 - jitter) - 1e-15);
      ASSERT_LE(d, 0.02 * (1 + jitter) + 1e-15);
      sum_s += d;
      short_ones += d < 0.015;
    }
    // The jitter is symmetric, so the mean stays 15 ms; its spread widens the bound
    // by at most 0.05 * 0.02 / sqrt(3) per draw (added in quadrature: under 1 %).
    EXPECT_NEAR(sum_s / kEpisodes, 0.015, 1.01 * uniform_mean_bound(kEpisodes, 0.01, 0.02)) << jitter;
    if (jitter == 0.0) {
      EXPECT_NEAR(short_ones, kEpisodes / 2, binomial_bound(kEpisodes, 0.5));
    }
  }
}

TEST(RecoilImpulseDraws, ProfileSetDrawsEachHalfTheTimeWithItsClosedFormImpulse) {
  PluginFixture fx(library(), kEpisodes);
  fx.set_text("profile", "rectangular, half_sine");
  fx.create();
  std::fill(fx.shot_time_s.begin(), fx.shot_time_s.end(), 0.1);
  fx.reset_all();
  // The impulse tells the shape: P d for the rectangle, 2/pi P d for the half-sine.
  const std::vector<double> impulse_n_s = impulse_over_episode(fx, 0.003, 0.2);
  int half_sines = 0;
  for (uint32_t env = 0; env < kEpisodes; ++env) {
    const double rectangle_n_s = peak_n(fx, env, 0) * duration_s(fx, env, 0);
    const double ratio = impulse_n_s[env] / rectangle_n_s;
    const bool half_sine = std::abs(ratio - 2.0 / std::numbers::pi) < 1e-9;
    ASSERT_TRUE(half_sine || std::abs(ratio - 1.0) < 1e-9) << "ratio " << ratio;
    half_sines += half_sine;
    ASSERT_NEAR(fx.shot_impulse_body_n_s[3 * env], impulse_n_s[env], 1e-12 * 11.0);
  }
  EXPECT_NEAR(half_sines, kEpisodes / 2, binomial_bound(kEpisodes, 0.5));
}

TEST(RecoilImpulseDraws, WithoutTheRangeKeysTheDrawsArePeakThenJitterPerShot) {
  // The draws a configuration without the range keys always had, recomputed
  // from the stream: per shot, the peak, then the jitter; nothing else.
  for (bool degenerate_ranges : {false, true}) {
    PluginFixture fx(library(), 8);
    fx.set("shots", 3);
    if (degenerate_ranges) {  // ranges of one value are off too
      fx.set("shots_max", 3);
      fx.set("shot_interval_max_s", 0.2);
      fx.set("duration_max_s", 0.01);
      fx.set_text("profile", "rectangular");
    }
    fx.create();
    fx.reset_all();
    for (uint32_t env = 0; env < 8; ++env) {
      uint64_t stream = PluginFixture::kDefaultSeed + env;
      for (uint32_t shot = 0; shot < 3; ++shot) {
        const double peak = recoil_rng_range(&stream, -1050.0, -950.0);
        const double duration = 0.01 * (1.0 + 0.05 * recoil_rng_range(&stream, -1.0, 1.0));
        EXPECT_EQ(peak_n(fx, env, shot), peak);
        EXPECT_EQ(duration_s(fx, env, shot), duration);
        EXPECT_EQ(offset_s(fx, env, shot), shot * 0.2);
      }
      EXPECT_EQ(fx.rng[env], stream) << "the stream advanced by other draws";
    }
  }
}

TEST(RecoilImpulseDraws, BadRangesAndSetsFailCreateNamingTheKey) {
  const auto create_error = [](auto configure) { return recoil::test::create_error(library(), configure); };
  const auto expect_names = [](const std::string& message, const std::string& key) {
    EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << message;
  };
  expect_names(create_error([](PluginFixture& fx) {
                 fx.set("shots", 3);
                 fx.set("shots_max", 2);
               }),
               "shots_max");
  expect_names(create_error([](PluginFixture& fx) {
                 fx.set("shot_interval_s", 0.3);
                 fx.set("shot_interval_max_s", 0.2);
               }),
               "shot_interval_max_s");
  expect_names(create_error([](PluginFixture& fx) {
                 fx.set("duration_s", 0.02);
                 fx.set("duration_max_s", 0.01);
               }),
               "duration_max_s");
  // The overlap rule holds for the longest drawn shot and the largest count.
  expect_names(create_error([](PluginFixture& fx) {
                 fx.set("shots", 2);
                 fx.set("shot_interval_s", 0.015);
                 fx.set("duration_max_s", 0.02);
               }),
               "shot_interval_s");
  expect_names(create_error([](PluginFixture& fx) {
                 fx.set("shots_max", 2);
                 fx.set("shot_interval_s", 0.005);
               }),
               "shot_interval_s");
  expect_names(create_error([](PluginFixture& fx) { fx.set("shots_max", 21); }), "shots_max");
  expect_names(create_error([](PluginFixture& fx) { fx.set("shots", -1); }), "shots");
  expect_names(create_error([](PluginFixture& fx) { fx.set("duration_max_s", 2.0); }), "duration_max_s");
  for (const char* profile : {"rectangular,rectangular", "rectangular,tabulated", "rectangular,triangle", "rectangular,"}) {
    const std::string message = create_error([profile](PluginFixture& fx) { fx.set_text("profile", profile); });
    expect_names(message, "profile");
  }
  EXPECT_EQ(create_error([](PluginFixture& fx) {
              fx.set("shots", 0);
              fx.set("shots_max", 4);
              fx.set("shot_interval_max_s", 0.5);
              fx.set("duration_max_s", 0.02);
              fx.set_text("profile", "half_sine,rectangular");
            }),
            "no error");
}

}  // namespace
