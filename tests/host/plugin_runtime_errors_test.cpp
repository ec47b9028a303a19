// Plugins that misbehave at run time: throw in create / reset / step, or
// return NaN. Each becomes a PluginError naming the plugin, carrying its
// message; the host never continues on a failed call.
#include <gtest/gtest.h>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::plugin_error;

// Two threads, four environments: errors come back from worker threads too.
recoil::Scenario scenario(const std::string& disturbance, const std::string& policy = "[policy]\nplugin = \"zero\"\n") {
  return recoil::parse_scenario("[scenario]\nenvs = 4\nthreads = 2\n[timing]\nepisode_steps = 100\n"
                                "[trigger]\nplugin = \"none\"\n[controller]\nplugin = \"hover_hold\"\n" +
                                    disturbance + policy,
                                "runtime.toml");
}

void run(recoil::VecEnv& env, int steps) {
  env.reset_all();
  for (int n = 0; n < steps; ++n) {
    env.act();
    env.step();
  }
}

TEST(PluginRuntimeErrors, PluginThatThrowsInStepIsNamedWithItsMessage) {
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario("[disturbance]\nplugin = \"throws\"\n[disturbance.config]\nthrow_at_s = 0.1\n"),
                     registry);
  int steps_done = 0;
  const std::string m = plugin_error([&] {
    env.reset_all();
    for (; steps_done < 50; ++steps_done) {
      env.act();
      env.step();
    }
  });
  EXPECT_CONTAINS(m, "disturbance plugin 'throws'");
  EXPECT_CONTAINS(m, "step failed");
  EXPECT_CONTAINS(m, "fixture failure in step() for env 0");  // the lowest chunk's error wins
  EXPECT_EQ(steps_done, 10);                                  // it ran until t = 0.1 s, then stopped
}

TEST(PluginRuntimeErrors, PluginThatThrowsInCreateIsNamedWithItsMessage) {
  auto registry = recoil::test::registry();
  const std::string m = plugin_error([&] {
    recoil::VecEnv env(scenario("[disturbance]\nplugin = \"throws\"\n[disturbance.config]\nwhere = \"create\"\n"),
                       registry);
  });
  EXPECT_CONTAINS(m, "disturbance plugin 'throws'");
  EXPECT_CONTAINS(m, "fixture failure in create()");
}

TEST(PluginRuntimeErrors, PluginThatThrowsInResetIsNamedWithItsMessage) {
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario("[disturbance]\nplugin = \"throws\"\n[disturbance.config]\nwhere = \"reset\"\n"),
                     registry);
  const std::string m = plugin_error([&] { env.reset_all(); });
  EXPECT_CONTAINS(m, "disturbance plugin 'throws'");
  EXPECT_CONTAINS(m, "reset failed: fixture failure in reset()");
}

TEST(PluginRuntimeErrors, DisturbanceReturningNaNForceIsNamed) {
  auto registry = recoil::test::registry();
  recoil::VecEnv env(
      scenario("[disturbance]\nplugin = \"nan_force\"\n[disturbance.config]\nnan_at_s = 0.05\nenv = 3\n"), registry);
  const std::string m = plugin_error([&] { run(env, 20); });
  EXPECT_CONTAINS(m, "disturbance plugin 'nan_force': returned a non-finite force or torque for env 3 at t = 0.05 s: ");
  EXPECT_CONTAINS(m, "(forces and torques must be finite)");
}

TEST(PluginRuntimeErrors, TriggerReturningNaNOrAHugeValueIsNamedNotBlamedOnThePolicy) {
  auto registry = recoil::test::registry();
  for (const char* value : {"nan", "inf", "1e30"}) {
    const recoil::Scenario s = recoil::parse_scenario(
        std::string("[scenario]\nenvs = 4\nthreads = 2\n[timing]\nepisode_steps = 100\n[disturbance]\nplugin = \"none\"\n"
                    "[trigger]\nplugin = \"bad_value\"\n[trigger.config]\nafter_s = 0.05\nvalue = \"") +
            value + "\"\n[controller]\nplugin = \"hover_hold\"\n[policy]\nplugin = \"zero\"\n",
        "trigger.toml");
    recoil::VecEnv env(s, registry);
    const std::string m = plugin_error([&] { run(env, 20); });
    EXPECT_CONTAINS(m, std::string("trigger plugin 'bad_value': returned ") +
                           (std::string(value) == "1e30" ? "the out-of-range trigger" : "a non-finite trigger") +
                           " for env 0 at t = 0.05 s: o_t = " +
                           (std::string(value) == "1e30" ? "1e+30" : value) + " (o_t must be finite and in [-1e6, 1e6])");
  }
  // In range: fine (|o_t| <= 1e6).
  const recoil::Scenario fine = recoil::parse_scenario(
      "[scenario]\nenvs = 2\n[timing]\nepisode_steps = 10\n[disturbance]\nplugin = \"none\"\n[trigger]\nplugin = "
      "\"bad_value\"\n[trigger.config]\nvalue = \"1e6\"\n[controller]\nplugin = \"hover_hold\"\n[policy]\nplugin = \"zero\"\n",
      "trigger.toml");
  recoil::VecEnv env(fine, registry);
  run(env, 5);
  EXPECT_EQ(env.buffers().trigger[0], 1e6);
}

TEST(PluginRuntimeErrors, PolicyReturningNaNActionIsNamed) {
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario("[disturbance]\nplugin = \"none\"\n",
                              "[policy]\nplugin = \"nan\"\n[policy.config]\nnan_at_s = 0.03\nenv = 2\n"),
                     registry);
  const std::string m = plugin_error([&] { run(env, 20); });
  EXPECT_CONTAINS(m, "policy plugin 'nan'");
  EXPECT_CONTAINS(m, "non-finite action");
  EXPECT_CONTAINS(m, "env 2");
}

TEST(PluginRuntimeErrors, PolicyActionOutsideMinusOneToOneIsRefusedLikeNaNWithEnvComponentAndValue) {
  auto registry = recoil::test::registry();
  struct Case {
    const char* value;
    int component;
    const char* expected;
  };
  for (const Case& c : {Case{"1e30", 0, "returned the out-of-range action for env 2 at t = 0.03 s: action[0] = 1e+30"},
                        Case{"-1.5", 2, "returned the out-of-range action for env 2 at t = 0.03 s: action[2] = -1.5"},
                        Case{"1.00001", 1, "returned the out-of-range action for env 2 at t = 0.03 s: action[1] = 1.00001"},
                        Case{"-inf", 1, "returned a non-finite action for env 2 at t = 0.03 s: action[1] = -inf"}}) {
    recoil::VecEnv env(scenario("[disturbance]\nplugin = \"none\"\n",
                                std::string("[policy]\nplugin = \"nan\"\n[policy.config]\nnan_at_s = 0.03\nenv = 2\n"
                                            "value = \"") + c.value + "\"\ncomponent = " + std::to_string(c.component) + "\n"),
                       registry);
    const std::string m = plugin_error([&] { run(env, 20); });
    EXPECT_CONTAINS(m, std::string("policy plugin 'nan': ") + c.expected);
    EXPECT_CONTAINS(m, "(actions must be finite and in [-1, 1])");
  }
  // The bounds themselves, and a float rounding past them by a few ulps (1 + 2^-23), are accepted.
  for (const char* value : {"1", "-1", "1.00000012", "-1.00000012"}) {
    recoil::VecEnv env(scenario("[disturbance]\nplugin = \"none\"\n",
                                std::string("[policy]\nplugin = \"nan\"\n[policy.config]\nenv = 1\nvalue = \"") + value +
                                    "\"\ncomponent = 0\n"),
                       registry);
    run(env, 5);
    EXPECT_EQ(std::abs(env.buffers().command[4 * 1 + 0]), env.scenario().action.max_collective_thrust_n) << value;
  }
}

// A controller commanding rotor speeds outside [0, airframe.max_rotor_speed_rad_s]
// (800 rad/s by default) is refused at the sub-step it does so, on four and six rotors.
TEST(PluginRuntimeErrors, ControllerRotorSpeedOutsideZeroToMaxIsRefusedLikeNaNWithEnvRotorAndValue) {
  auto registry = recoil::test::registry();
  struct Case {
    const char* value;
    const char* expected;
  };
  for (const char* rotors : {"quad_x", "hex_x"})
    for (const Case& c : {Case{"1e9", "returned the out-of-range rotor speed for env 3 at t = 0.05 s: rotor 2 = 1e+09 rad/s"},
                          Case{"-600", "returned the out-of-range rotor speed for env 3 at t = 0.05 s: rotor 2 = -600 rad/s"},
                          Case{"800.001", "returned the out-of-range rotor speed for env 3 at t = 0.05 s: rotor 2 = 800.001 rad/s"},
                          Case{"nan", "returned a non-finite rotor speed for env 3 at t = 0.05 s: rotor 2 = nan rad/s"},
                          Case{"inf", "returned a non-finite rotor speed for env 3 at t = 0.05 s: rotor 2 = inf rad/s"}}) {
      const recoil::Scenario s = recoil::parse_scenario(
          std::string("[scenario]\nenvs = 4\nthreads = 2\n[timing]\nepisode_steps = 100\n[airframe]\nrotors = \"") +
              rotors + "\"\n[disturbance]\nplugin = \"none\"\n[trigger]\nplugin = \"none\"\n"
              "[controller]\nplugin = \"fixed_speed\"\n[controller.config]\nafter_s = 0.05\nrotor = 2\nenv = 3\nvalue = \"" +
              c.value + "\"\n[policy]\nplugin = \"zero\"\n",
          "controller.toml");
      recoil::VecEnv env(s, registry);
      int steps_done = 0;
      const std::string m = plugin_error([&] {
        env.reset_all();
        for (; steps_done < 20; ++steps_done) {
          env.act();
          env.step();
        }
      });
      EXPECT_CONTAINS(m, std::string("controller plugin 'fixed_speed': ") + c.expected) << rotors;
      EXPECT_CONTAINS(m, "(rotor speeds must be finite and in [0, 800] rad/s, airframe.max_rotor_speed_rad_s)");
      EXPECT_EQ(steps_done, 5) << rotors << " " << c.value;  // refused in the step that reaches t = 0.05 s
    }
  // 0 and the maximum are in range.
  for (const char* value : {"0", "800"}) {
    const recoil::Scenario s = recoil::parse_scenario(
        std::string("[scenario]\nenvs = 2\n[timing]\nepisode_steps = 10\n[disturbance]\nplugin = \"none\"\n"
                    "[trigger]\nplugin = \"none\"\n[controller]\nplugin = \"fixed_speed\"\n[controller.config]\nvalue = \"") +
            value + "\"\n[policy]\nplugin = \"zero\"\n",
        "controller.toml");
    recoil::VecEnv env(s, registry);
    run(env, 3);
    EXPECT_EQ(env.buffers().rotor_speed_rad_s[0], std::stod(value));
  }
}

TEST(PluginRuntimeErrors, NaNActionFromATrainerIsRefusedToo) {
  // No policy plugin: the caller writes the actions (the trainer's path).
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario("[disturbance]\nplugin = \"none\"\n"), registry, /*load_policy=*/false);
  EXPECT_FALSE(env.has_policy());
  env.reset_all();
  EXPECT_CONTAINS(plugin_error([&] { env.act(); }), "without a policy plugin");
  env.buffers().action[3 * 1 + 0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_CONTAINS(plugin_error([&] { env.step(); }), "non-finite action for env 1");
}

TEST(PluginRuntimeErrors, EveryBadSlotIsReportedWhenTheEnvironmentIsBuilt) {
  auto registry = recoil::test::registry();
  const recoil::Scenario s = recoil::parse_scenario(
      "[disturbance]\nplugin = \"wrong_abi\"\n[trigger]\nplugin = \"nope\"\n[controller]\nplugin = \"misfiled\"\n"
      "[policy]\nplugin = \"zero\"\n",
      "slots.toml");
  const auto m = recoil::test::scenario_errors([&] { recoil::VecEnv env(s, registry); });
  EXPECT_SOME_MESSAGE(m, "slots.toml:2: disturbance.plugin:", "disturbance_wrong_abi.so", "ABI");
  EXPECT_SOME_MESSAGE(m, "slots.toml:4: trigger.plugin:", "no trigger plugin named 'nope'");
  EXPECT_SOME_MESSAGE(m, "slots.toml:6: controller.plugin:", "no controller plugin named 'misfiled'");
}

}  // namespace
