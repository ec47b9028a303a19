// disturbance "recoil_impulse" against closed forms: impulse of each profile,
// bounds of the averaged force, bursts, the drawn peaks and their determinism.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "plugin_checks.hpp"
#include "plugin_paths.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

using recoil::testing::PluginFixture;

constexpr uint32_t kMaxShots = 20;  // state layout: [peak_n[20], duration_s[20]]

std::string recoil_impulse_library() { return recoil::test::plugin_library("disturbance", "recoil_impulse"); }

double drawn_peak_n(PluginFixture& fx, uint32_t env, uint32_t shot) { return fx.state_of(env)[shot]; }
double drawn_duration_s(PluginFixture& fx, uint32_t env, uint32_t shot) { return fx.state_of(env)[kMaxShots + shot]; }

// Steps every environment over [0, end_s) with steps of dt_s, time_s = k dt_s
// (not accumulated), and returns each environment's impulse along body x.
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

// Shot times that fall on, between and across step boundaries.
void set_varied_shot_times(PluginFixture& fx) {
  for (uint32_t env = 0; env < fx.num_envs(); ++env) fx.shot_time_s[env] = 0.1 + 0.0123456789 * env;
}

const std::vector<double> kStepSizes_s = {1e-4, 2.5e-4, 7.3e-4, 1e-3,  1.7e-3, 3e-3, 4.9e-3,
                                          0.01, 0.0137, 0.02,   0.031, 0.05,   0.1};

TEST(RecoilImpulse, RectangularImpulseEqualsPeakTimesDurationForAnyStepSize) {
  PluginFixture fx(recoil_impulse_library(), 8);
  fx.create();
  fx.reset_all();
  set_varied_shot_times(fx);
  for (double dt_s : kStepSizes_s) {
    const std::vector<double> impulse_n_s = impulse_over_episode(fx, dt_s, 0.5);
    for (uint32_t env = 0; env < fx.num_envs(); ++env) {
      const double expected_n_s = drawn_peak_n(fx, env, 0) * drawn_duration_s(fx, env, 0);
      EXPECT_NEAR(impulse_n_s[env], expected_n_s, 1e-12 * std::abs(expected_n_s))
          << "dt_s = " << dt_s << ", env " << env;
    }
  }
}

TEST(RecoilImpulse, HalfSineImpulseIsTwoOverPiOfPeakTimesDuration) {
  PluginFixture fx(recoil_impulse_library(), 8);
  fx.set_text("profile", "half_sine");
  fx.create();
  fx.reset_all();
  set_varied_shot_times(fx);
  for (double dt_s : kStepSizes_s) {
    const std::vector<double> impulse_n_s = impulse_over_episode(fx, dt_s, 0.5);
    for (uint32_t env = 0; env < fx.num_envs(); ++env) {
      const double expected_n_s = 2.0 / std::numbers::pi * drawn_peak_n(fx, env, 0) * drawn_duration_s(fx, env, 0);
      EXPECT_NEAR(impulse_n_s[env], expected_n_s, 1e-12 * std::abs(expected_n_s))
          << "dt_s = " << dt_s << ", env " << env;
    }
  }
}

TEST(RecoilImpulse, DefaultShotGivesAboutTenNewtonSecondsBackwards) {
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.create();
  fx.reset_all();
  fx.shot_time_s[0] = 0.05;
  const double impulse_n_s = impulse_over_episode(fx, 0.01, 0.2)[0];
  // docs/model.md §2: peak in [-1050, -950] N, 10 ms ± 5 %.
  EXPECT_LT(impulse_n_s, -950.0 * 0.0095);
  EXPECT_GT(impulse_n_s, -1050.0 * 0.0105);
}

TEST(RecoilImpulse, AveragedForceNeverExceedsPeak) {
  for (const char* profile : {"rectangular", "half_sine"}) {
    PluginFixture fx(recoil_impulse_library(), 8);
    fx.set_text("profile", profile);
    fx.create();
    fx.reset_all();
    set_varied_shot_times(fx);
    for (double dt_s : kStepSizes_s) {
      const long steps = static_cast<long>(std::ceil(0.5 / dt_s));
      for (long k = 0; k < steps; ++k) {
        std::fill(fx.time_s.begin(), fx.time_s.end(), k * dt_s);
        fx.step(dt_s);
        for (uint32_t env = 0; env < fx.num_envs(); ++env) {
          const double peak_n = drawn_peak_n(fx, env, 0);  // negative
          ASSERT_LE(fx.force_body_n[3 * env], 0.0);
          ASSERT_GE(fx.force_body_n[3 * env], peak_n * (1.0 + 1e-12)) << profile << ", dt_s = " << dt_s;
        }
      }
    }
  }
}

TEST(RecoilImpulse, ForceIsAlongBodyXOnlyAndTorqueIsZero) {
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.create();
  fx.reset_all();
  fx.shot_time_s[0] = 0.0;
  fx.time_s[0] = 0.0;
  fx.step(0.01);
  EXPECT_LT(fx.force_body_n[0], -900.0);
  EXPECT_EQ(fx.force_body_n[1], 0.0);
  EXPECT_EQ(fx.force_body_n[2], 0.0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(fx.torque_body_nm[k], 0.0);
}

TEST(RecoilImpulse, NoForceWithoutAShot) {
  PluginFixture fx(recoil_impulse_library(), 2);
  fx.set("shots", 3);
  fx.create();
  fx.reset_all();
  // env 0: no shot this episode (+inf); env 1: a shot at 1 s, looked at before and after.
  fx.shot_time_s[1] = 1.0;
  for (double time_s : {0.0, 0.5, 0.99, 1.0 + 0.5 + 0.011, 3.0, 100.0}) {
    std::fill(fx.time_s.begin(), fx.time_s.end(), time_s);
    fx.step(0.01);
    EXPECT_EQ(fx.force_body_n[0], 0.0) << time_s;
    EXPECT_EQ(fx.force_body_n[3], 0.0) << time_s;
  }
}

TEST(RecoilImpulse, BurstOfThreeShotsGivesThreeTimesTheImpulse) {
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.set("peak_force_min_n", -1000.0);
  fx.set("peak_force_max_n", -1000.0);
  fx.set("duration_jitter", 0.0);
  fx.set("shots", 3);
  fx.set("shot_interval_s", 0.2);
  fx.create();
  fx.reset_all();
  fx.shot_time_s[0] = 0.1234;
  for (double dt_s : {1e-3, 0.0037, 0.01}) {
    const double impulse_n_s = impulse_over_episode(fx, dt_s, 1.0)[0];
    EXPECT_NEAR(impulse_n_s, 3.0 * -1000.0 * 0.01, 1e-12 * 30.0) << "dt_s = " << dt_s;
  }
}

TEST(RecoilImpulse, BurstShotsEachHaveTheirOwnDrawAndLandAtTheirInterval) {
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.set("shots", 3);
  fx.set("shot_interval_s", 0.25);
  fx.create();
  fx.reset_all();
  fx.shot_time_s[0] = 1.0;
  EXPECT_NE(drawn_peak_n(fx, 0, 0), drawn_peak_n(fx, 0, 1));
  EXPECT_NE(drawn_peak_n(fx, 0, 1), drawn_peak_n(fx, 0, 2));
  double total_n_s = 0.0;
  for (uint32_t shot = 0; shot < 3; ++shot) total_n_s += drawn_peak_n(fx, 0, shot) * drawn_duration_s(fx, 0, shot);
  EXPECT_NEAR(impulse_over_episode(fx, 0.001, 2.0)[0], total_n_s, 1e-12 * std::abs(total_n_s));
  // Inside the third shot's window the force is that shot's peak.
  fx.time_s[0] = 1.5 + 0.001;
  fx.step(0.001);
  EXPECT_NEAR(fx.force_body_n[0], drawn_peak_n(fx, 0, 2), 1e-9);
  // Unused shot slots stay empty.
  EXPECT_EQ(drawn_peak_n(fx, 0, 3), 0.0);
}

TEST(RecoilImpulse, DrawnPeaksAndDurationsStayInTheirRanges) {
  PluginFixture fx(recoil_impulse_library(), 2000);
  fx.create();
  fx.reset_all();
  double peak_sum_n = 0.0;
  for (uint32_t env = 0; env < fx.num_envs(); ++env) {
    const double peak_n = drawn_peak_n(fx, env, 0);
    ASSERT_GE(peak_n, -1050.0);
    ASSERT_LE(peak_n, -950.0);
    ASSERT_GE(drawn_duration_s(fx, env, 0), 0.01 * 0.95);
    ASSERT_LE(drawn_duration_s(fx, env, 0), 0.01 * 1.05);
    peak_sum_n += peak_n;
  }
  // Uniform on [-1050, -950]: mean -1000, standard error of the mean ~0.65 N.
  EXPECT_NEAR(peak_sum_n / fx.num_envs(), -1000.0, 4.0);
}

TEST(RecoilImpulse, DrawsRepeatForTheSameSeedAndDifferForAnother) {
  recoil::test::expect_draws_follow_the_seed(recoil_impulse_library(), 16,
                                             [](PluginFixture& fx) { fx.set("shots", 4); });
}

TEST(RecoilImpulse, StepsOnDisjointRangesMatchOneStepOverAll) {
  PluginFixture whole(recoil_impulse_library(), 6);
  PluginFixture split(recoil_impulse_library(), 6);
  for (PluginFixture* fx : {&whole, &split}) {
    fx->set_text("profile", "half_sine");
    fx->create();
    fx->reset_all();
    for (uint32_t env = 0; env < 6; ++env) {
      fx->shot_time_s[env] = 0.101 + 0.001 * env;
      fx->time_s[env] = 0.1 + 0.002 * env;
    }
  }
  whole.step(0.004);
  split.step_range(0, 2, 0.004);
  split.step_range(2, 4, 0.004);
  EXPECT_EQ(whole.force_body_n, split.force_body_n);
}

TEST(RecoilImpulse, BadProfileFailsCreateNamingTheKey) {
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.set_text("profile", "triangle");
  try {
    fx.create();
    FAIL() << "create() accepted profile = triangle";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'profile'"), std::string::npos) << message;
    EXPECT_NE(message.find("rectangular"), std::string::npos) << message;
    EXPECT_NE(message.find("half_sine"), std::string::npos) << message;
  }
}

TEST(RecoilImpulse, InconsistentSettingsFailCreateNamingTheKey) {
  const auto create_error = [](auto configure) {
    return recoil::test::create_error(recoil_impulse_library(), configure);
  };
  EXPECT_NE(create_error([](PluginFixture& fx) {
              fx.set("peak_force_min_n", -900.0);
              fx.set("peak_force_max_n", -1000.0);
            }).find("peak_force_max_n"),
            std::string::npos);
  EXPECT_NE(create_error([](PluginFixture& fx) {
              fx.set("shots", 2);
              fx.set("shot_interval_s", 0.005);
            }).find("shot_interval_s"),
            std::string::npos);
  EXPECT_NE(create_error([](PluginFixture& fx) { fx.set("shots", 21); }).find("shots"), std::string::npos);
  EXPECT_NE(create_error([](PluginFixture& fx) { fx.set("shots", 2.5); }).find("shots"), std::string::npos);
  EXPECT_NE(create_error([](PluginFixture& fx) { fx.set("duration_jitter", 0.6); }).find("duration_jitter"),
            std::string::npos);
}

// A force curve from a CSV file (profile "tabulated"), in a folder of its own.
struct CurveFile {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("recoil_curve_" + std::to_string(::getpid()));
  CurveFile() { std::filesystem::create_directories(dir); }
  ~CurveFile() { std::filesystem::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
};

void make_tabulated(PluginFixture& fx, const CurveFile& files, const std::string& name) {
  fx.set_text("profile", "tabulated");
  fx.set_text("curve_file", name);
  fx.base_dir = files.dir.string();
}

TEST(RecoilImpulse, TabulatedTriangleImpulseIsHalfPeakTimesDrawnDurationForAnyStepSize) {
  // A triangle of 10 ms peaking at −500 N after 4 ms: normalised to 1 at its
  // peak, its integral is half its length; scaled by the drawn peak P and
  // stretched to the drawn duration d, the impulse is P d / 2.
  CurveFile files;
  files.write("triangle.csv", "# a test curve\ntime_s,force_n\n0,0\n0.004,-500\n0.01,0\n");
  PluginFixture fx(recoil_impulse_library(), 8);
  make_tabulated(fx, files, "triangle.csv");
  fx.create();
  fx.reset_all();
  set_varied_shot_times(fx);
  for (uint32_t env = 0; env < fx.num_envs(); ++env) {
    EXPECT_GE(drawn_duration_s(fx, env, 0), 0.01 * 0.95);
    EXPECT_LE(drawn_duration_s(fx, env, 0), 0.01 * 1.05);
  }
  for (double dt_s : kStepSizes_s) {
    const std::vector<double> impulse_n_s = impulse_over_episode(fx, dt_s, 0.5);
    for (uint32_t env = 0; env < fx.num_envs(); ++env) {
      const double expected_n_s = 0.5 * drawn_peak_n(fx, env, 0) * drawn_duration_s(fx, env, 0);
      EXPECT_NEAR(impulse_n_s[env], expected_n_s, 1e-12 * std::abs(expected_n_s)) << "dt_s = " << dt_s;
    }
  }
  // Pushes backwards, like the drawn peak, whatever the sign in the file.
  EXPECT_LT(impulse_over_episode(fx, 0.01, 0.5)[0], 0.0);
}

TEST(RecoilImpulse, TabulatedFlatCurveEqualsTheRectangularProfile) {
  CurveFile files;
  files.write("flat.csv", "time_s,force_n\n0,-7\n0.01,-7\n");
  PluginFixture table(recoil_impulse_library(), 6);
  make_tabulated(table, files, "flat.csv");
  PluginFixture rectangle(recoil_impulse_library(), 6);
  for (PluginFixture* fx : {&table, &rectangle}) {
    fx->create();
    fx->reset_all();
    set_varied_shot_times(*fx);
  }
  for (double dt_s : {1e-3, 0.01, 0.0137}) {
    const auto a = impulse_over_episode(table, dt_s, 0.5), b = impulse_over_episode(rectangle, dt_s, 0.5);
    for (uint32_t env = 0; env < 6; ++env) EXPECT_NEAR(a[env], b[env], 1e-12 * std::abs(b[env])) << dt_s;
  }
}

TEST(RecoilImpulse, ShippedExampleCurveLoadsAndCarriesMostOfItsRectangle) {
  PluginFixture fx(recoil_impulse_library(), 4);
  fx.set_text("profile", "tabulated");
  fx.set_text("curve_file", "curves/water_cannon_recoil.csv");
  fx.base_dir = std::string(RECOIL_TEST_SOURCE_DIR) + "/scenarios";
  fx.create();
  fx.reset_all();
  set_varied_shot_times(fx);
  const auto impulse_n_s = impulse_over_episode(fx, 0.01, 0.5);
  for (uint32_t env = 0; env < 4; ++env) {
    const double rectangle_n_s = drawn_peak_n(fx, env, 0) * drawn_duration_s(fx, env, 0);
    EXPECT_GT(impulse_n_s[env] / rectangle_n_s, 0.4);
    EXPECT_LT(impulse_n_s[env] / rectangle_n_s, 1.0);
  }
}

TEST(RecoilImpulse, BadCurveFilesFailCreateNamingFileAndLine) {
  CurveFile files;
  const auto create_error = [&](const std::string& name, const std::string& text) {
    if (!text.empty()) files.write(name, text);
    return recoil::test::create_error(recoil_impulse_library(),
                                      [&](PluginFixture& fx) { make_tabulated(fx, files, name); });
  };
  auto expect_error = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << message;
  };
  expect_error(create_error("missing.csv", ""), "missing.csv: cannot open force curve file: no such file");
  expect_error(create_error("header.csv", "t,f\n0,1\n1e-3,1\n"), "header.csv:1: expected the header 'time_s,force_n'");
  expect_error(create_error("back.csv", "time_s,force_n\n0,1\n0.002,1\n0.001,1\n"), "back.csv:4: time_s must increase");
  expect_error(create_error("late.csv", "time_s,force_n\n0.001,1\n0.002,1\n"), "late.csv:2: the curve must start");
  expect_error(create_error("text.csv", "time_s,force_n\n0,1\n0.002,lots\n"), "text.csv:3: expected two numbers");
  expect_error(create_error("one.csv", "time_s,force_n\n0,1\n"), "at least two points");
  // 1e-300 s after 0: the slope 1 / 1e-300 would overflow to inf, and the force to NaN.
  expect_error(create_error("tiny.csv", "time_s,force_n\n0,0\n1e-300,1\n0.01,0\n"),
               "tiny.csv:3: time_s must increase by at least 1e-9 s");
  expect_error(create_error("zero.csv", "time_s,force_n\n0,0\n0.01,0\n"), "zero throughout");
  // A curve file with another profile is a mistake, not a silent no-op.
  PluginFixture fx(recoil_impulse_library(), 1);
  fx.set_text("curve_file", "x.csv");
  try {
    fx.create();
    ADD_FAILURE() << "curve_file accepted with the rectangular profile";
  } catch (const std::runtime_error& e) {
    expect_error(e.what(), "only with profile \"tabulated\"");
  }
}

TEST(RecoilImpulse, CurveFilesThatAreNotSmallRegularFilesAreRefusedBeforeReading) {
  // /dev/zero was read until memory ran out; a folder, a pipe and a file past
  // the 16 MiB limit are refused too, each in one line naming the file.
  CurveFile files;
  std::filesystem::create_directories(files.dir / "folder.csv");
  ASSERT_EQ(::mkfifo((files.dir / "pipe.csv").c_str(), 0600), 0);
  files.write("huge.csv", "");
  std::filesystem::resize_file((files.dir / "huge.csv"), (uint64_t{16} << 20) + 1);  // sparse: nothing is written
  const auto create_error = [&](const std::string& name) {
    return recoil::test::create_error(recoil_impulse_library(),
                                      [&](PluginFixture& fx) { make_tabulated(fx, files, name); });
  };
  const std::string dir = files.dir.string();
  EXPECT_NE(create_error("/dev/zero").find("config key 'curve_file': /dev/zero: is a device, pipe or socket, not a force "
                                           "curve file (a regular file)"),
            std::string::npos)
      << create_error("/dev/zero");
  EXPECT_NE(create_error("folder.csv").find(dir + "/folder.csv: is a folder, not a force curve file"), std::string::npos);
  EXPECT_NE(create_error("pipe.csv").find(dir + "/pipe.csv: is a device, pipe or socket"), std::string::npos);
  EXPECT_NE(create_error("huge.csv").find(dir + "/huge.csv: 16777217 bytes: too large for a force curve file (at most "
                                          "16777216)"),
            std::string::npos)
      << create_error("huge.csv");
}

}  // namespace
