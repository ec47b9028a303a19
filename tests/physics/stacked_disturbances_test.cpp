// ABI 2 in the host: stacked disturbances sum (constant_force + recoil_impulse
// against the closed form Δv = (F t + J) / m), and the privileged facts reach
// only a policy that sets RECOIL_FLAG_PRIVILEGED. Test-only plugins:
// controller "hover_hold" (level hover at Ω_h), policies "zero", "fact_probe"
// and "privileged_probe".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::VecEnv;

constexpr double kMass_kg = 3.1;
constexpr double kPush_n = 20.0;              // constant_force along body x
constexpr double kImpulse_n_s = -1000 * 0.01;  // recoil: -1000 N for 10 ms
constexpr double kShot_s = 1.5;

// A level hover (no randomisation), the shot at 1.5 s, and `disturbances`.
std::string scenario_text(const std::string& disturbances, const std::string& policy = "zero") {
  return "[scenario]\nenvs = 2\nthreads = 1\n[timing]\npolicy_dt_s = 0.01\nepisode_steps = 5000\n"
         "[reward]\nmax_error_m = 1000.0\n[trigger]\nplugin = \"none\"\n[policy]\nplugin = \"" + policy + "\"\n"
         "[controller]\nplugin = \"hover_hold\"\n"
         "[shot]\nfire_time_min_s = 1.0\nfire_time_max_s = 1.0\nlead_time_s = 0.5\njitter_s = 0.0\n" + disturbances;
}

const std::string kConstant = "plugin = \"constant_force\"\n[disturbance.config]\nforce_x_n = 20.0\n";
const std::string kRecoil =
    "plugin = \"recoil_impulse\"\n[disturbance.config]\npeak_force_min_n = -1000.0\npeak_force_max_n = -1000.0\n"
    "duration_s = 0.01\nduration_jitter = 0.0\n";

struct Flight {
  double dv_x = 0, dv_y = 0, dv_z = 0;  // over [1.4 s, 1.7 s)
  double shot_step_force_n = 0;         // mean body-x force of the step holding the shot
};

Flight fly(const std::string& text) {
  auto registry = recoil::test::registry();
  VecEnv env(recoil::parse_scenario(text, "stacked.toml"), registry);
  env.reset_all();
  const auto& b = env.buffers();
  while (b.time_s[0] < 1.4 - 1e-9) {
    env.act();
    env.step();
  }
  const double v0[3] = {b.velocity_m_s[0], b.velocity_m_s[1], b.velocity_m_s[2]};
  Flight f;
  while (b.time_s[0] < 1.7 - 1e-9) {
    const bool holds_shot = b.time_s[0] <= kShot_s + 1e-9 && b.time_s[0] > kShot_s - 0.01 + 1e-9;
    env.act();
    env.step();
    if (holds_shot) f.shot_step_force_n = b.step_force_body_n[0];
  }
  f.dv_x = b.velocity_m_s[0] - v0[0];
  f.dv_y = b.velocity_m_s[1] - v0[1];
  f.dv_z = b.velocity_m_s[2] - v0[2];
  return f;
}

TEST(StackedDisturbances, ConstantForcePlusRecoilSumToTheClosedFormDeltaV) {
  const Flight both = fly(scenario_text("[[disturbance]]\n" + kConstant + "[[disturbance]]\n" + kRecoil));
  const Flight push = fly(scenario_text("[disturbance]\n" + kConstant));
  const Flight shot = fly(scenario_text("[disturbance]\n" + kRecoil));
  // Level airframe, body x = world x: Δv_x = (F t + J) / m over the 0.3 s window.
  const double want = (kPush_n * 0.3 + kImpulse_n_s) / kMass_kg;
  std::printf("[ measured ] constant 20 N + recoil 10 N s over 0.3 s: dv_x = %.12f m/s, closed form %.12f m/s\n",
              both.dv_x, want);
  EXPECT_NEAR(both.dv_x, want, 1e-9);
  EXPECT_NEAR(both.dv_y, 0.0, 1e-12);
  EXPECT_NEAR(both.dv_z, 0.0, 1e-9);
  // The sum is the sum of the parts, and the step with the shot carries both forces.
  EXPECT_NEAR(both.dv_x, push.dv_x + shot.dv_x, 1e-12);
  EXPECT_NEAR(push.dv_x, kPush_n * 0.3 / kMass_kg, 1e-9);
  EXPECT_NEAR(shot.dv_x, kImpulse_n_s / kMass_kg, 1e-9);
  EXPECT_NEAR(both.shot_step_force_n, kPush_n - 1000.0, 1e-9);
}

TEST(StackedDisturbances, EachEntryHasItsOwnRandomStreamAndTheFirstKeepsItsOwn) {
  // Two recoils drawing peaks in a range: the first draws what a lone recoil
  // draws (same stream), the second draws something else.
  const std::string ranged =
      "plugin = \"recoil_impulse\"\n[disturbance.config]\npeak_force_min_n = -1100.0\npeak_force_max_n = -900.0\n";
  auto registry = recoil::test::registry();
  VecEnv one(recoil::parse_scenario(scenario_text("[disturbance]\n" + ranged), "a.toml"), registry);
  VecEnv two(recoil::parse_scenario(scenario_text("[[disturbance]]\n" + ranged + "[[disturbance]]\n" + ranged), "b.toml"),
             registry);
  one.reset_all();
  two.reset_all();
  const double lone = one.buffers().shot_impulse_body_n_s[0];
  const double pair = two.buffers().shot_impulse_body_n_s[0];
  EXPECT_LT(lone, -9.0 * 0.0095);
  EXPECT_NE(pair, 2 * lone);                      // the second entry drew differently
  EXPECT_LT(std::abs(pair - lone), 1100 * 0.0105);  // ... a second recoil's worth
}

TEST(PrivilegedFacts, ReachOnlyAPolicyThatAsksAndAreTheSumOverTheDisturbances) {
  const std::string disturbances = "[[disturbance]]\n" + kConstant + "[[disturbance]]\n" + kRecoil;
  auto registry = recoil::test::registry();
  {
    VecEnv env(recoil::parse_scenario(scenario_text(disturbances, "privileged_probe"), "p.toml"), registry);
    env.reset_all();
    // The host's sums: recoil -10 N s along x (constant_force delivers no shot), 10 ms.
    EXPECT_NEAR(env.buffers().shot_impulse_body_n_s[0], kImpulse_n_s, 1e-12);
    EXPECT_EQ(env.buffers().shot_impulse_body_n_s[1], 0.0);
    EXPECT_NEAR(env.buffers().shot_duration_s[0], 0.01, 1e-15);
    env.act();
    const float* a = env.buffers().action.data();
    EXPECT_EQ(a[0], 0.5f);  // every shot time and fact given
    EXPECT_NEAR(a[1], kImpulse_n_s / 100, 1e-6);
    EXPECT_NEAR(a[2], 0.01 * 10, 1e-6);
  }
  {
    VecEnv env(recoil::parse_scenario(scenario_text(disturbances, "fact_probe"), "p.toml"), registry);
    env.reset_all();
    env.act();
    const float* a = env.buffers().action.data();
    EXPECT_EQ(a[0], -0.5f);  // all NULL
    EXPECT_EQ(a[1], 0.0f);
    EXPECT_EQ(a[2], 0.0f);
  }
}

TEST(PrivilegedFacts, ZeroWhenTheEpisodeHasNoShot) {
  auto registry = recoil::test::registry();
  VecEnv env(recoil::parse_scenario(scenario_text("[disturbance]\n" + kRecoil, "privileged_probe"), "p.toml",
                                    {"shot.enabled=false"}),
             registry);
  env.reset_all();
  EXPECT_EQ(env.buffers().shot_impulse_body_n_s[0], 0.0);
  EXPECT_EQ(env.buffers().shot_duration_s[0], 0.0);
}

}  // namespace

namespace {

// The shot impulses (summed over the entries) of three successive episodes of each environment.
std::vector<double> drawn_impulses(const std::string& disturbances) {
  auto registry = recoil::test::registry();
  VecEnv env(recoil::parse_scenario(scenario_text(disturbances), "streams.toml"), registry);
  std::vector<double> drawn;
  for (int episode = 0; episode < 3; ++episode) {
    env.reset_all();
    for (uint32_t i = 0; i < env.num_envs(); ++i) drawn.push_back(env.buffers().shot_impulse_body_n_s[3 * i]);
  }
  return drawn;
}

}  // namespace

TEST(StackedDisturbances, AnEntrysDrawsDoNotDependOnTheOtherEntries) {
  const std::string ranged =
      "plugin = \"recoil_impulse\"\n[disturbance.config]\npeak_force_min_n = -1100.0\npeak_force_max_n = -900.0\n";
  // Entries that deliver no shot leave the sum to the recoil: what it drew.
  const std::string quiet = "plugin = \"none\"\n";
  const std::string push = kConstant;
  // The first entry: alone, and with any second entry after it.
  const std::vector<double> lone = drawn_impulses("[disturbance]\n" + ranged);
  for (double j : lone) EXPECT_LT(j, -900 * 0.0095);
  EXPECT_EQ(drawn_impulses("[[disturbance]]\n" + ranged + "[[disturbance]]\n" + quiet), lone);
  EXPECT_EQ(drawn_impulses("[[disturbance]]\n" + ranged + "[[disturbance]]\n" + push), lone);
  EXPECT_EQ(drawn_impulses("[[disturbance]]\n" + ranged + "[[disturbance]]\n" + push + "[[disturbance]]\n" + quiet), lone);
  // The second entry: the same whatever the first is, and whatever follows it.
  const std::vector<double> second = drawn_impulses("[[disturbance]]\n" + quiet + "[[disturbance]]\n" + ranged);
  EXPECT_NE(second, lone);  // a stream of its own
  EXPECT_EQ(drawn_impulses("[[disturbance]]\n" + push + "[[disturbance]]\n" + ranged), second);
  EXPECT_EQ(drawn_impulses("[[disturbance]]\n" + push + "[[disturbance]]\n" + ranged + "[[disturbance]]\n" + quiet), second);
}
