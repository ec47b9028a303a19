// The header writer on its own (no policy file, no scenario reader): a
// hand-made policy and training setup unlike the shipped ones (a 2 kg
// hexarotor, a rate loop at 4 sub-steps, a latency, a string setting), and
// the constants the header defines for it, computed by hand.
#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "recoil/deploy/c_export.hpp"
#include "recoil/deploy/px4_module.hpp"

namespace recoil::deploy {
namespace {

DensePolicy small_policy() {
  DensePolicy p;
  p.source_file = "runs/hex/policy.pt";
  p.observation_size = 38;
  p.history_steps = 1;
  p.max_collective_thrust_n = 20;
  p.max_body_rate_rad_s = 4;
  p.policy_dt_s = 0.02;
  p.trained_on = "scenario 'hex'";
  p.trigger_plugin = "countdown";
  p.trigger_config_toml = "level = 2.0\n";
  p.disturbance_plugin = "recoil_impulse";
  p.input_mean.assign(38, 0.0f);
  p.input_inv_std.assign(38, 1.0f);
  p.clip = 5;
  DenseLayer out;
  out.inputs = 38;
  out.outputs = 3;
  out.weight.assign(3 * 38, 0.0f);
  out.bias.assign(3, 0.0f);
  p.layers.push_back(out);
  return p;
}

TrainingSetup hexarotor() {
  TrainingSetup t;
  t.scenario_file = "hex.toml";
  t.overrides = {"airframe.mass_kg=2"};
  t.scenario_name = "hex";
  t.mass_kg = 2.0;
  t.gravity_m_s2 = 9.81;
  t.inertia_kg_m2 = {0.02, 0.03, 0.04};
  t.rotor_layout = "hex_x";
  for (int i = 0; i < 6; ++i) {
    const double angle = M_PI / 6 + i * M_PI / 3;
    t.rotor_position_m.insert(t.rotor_position_m.end(), {0.3 * std::cos(angle), 0.3 * std::sin(angle), 0.0});
    t.rotor_spin.push_back(i % 2 ? -1.0 : 1.0);
  }
  t.thrust_coefficient = 1e-5;
  t.yaw_torque_per_thrust_m = 0.015;
  t.max_rotor_speed_rad_s = 1000;
  t.rotor_time_constant_s = 0.02;
  t.policy_dt_s = 0.02;
  t.physics_substeps = 4;
  t.max_collective_thrust_n = 20;
  t.max_body_rate_rad_s = 4;
  t.latency_min_steps = 1;
  t.latency_max_steps = 3;
  t.history_steps = 1;
  t.initial_attitude_rad = {0.1, 0.2, 0.3};
  t.lead_time_s = 0.8;
  t.jitter_s = 0.01;
  t.disturbance_names = "recoil_impulse";
  t.trigger = {"countdown", "a countdown", {{"level", true, 2.0, "", "signal value"}}};
  t.controller = {"my_rates", "a rate loop", {{"kp_per_s", true, 40.0, "", "P gain (rad/s² per rad/s)"},
                                              {"mode", false, 0, "fast", "a text setting"}}};
  return t;
}

// NAME -> value text of every "#define NAME value" line.
std::map<std::string, std::string> defines_of(const std::string& header) {
  std::map<std::string, std::string> defines;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("#define ", 0) != 0) continue;
    const size_t name_end = line.find(' ', 8);
    if (name_end != std::string::npos) defines[line.substr(8, name_end - 8)] = line.substr(name_end + 1);
  }
  return defines;
}

double number_of(const std::map<std::string, std::string>& defines, const std::string& name) {
  const auto it = defines.find(name);
  if (it == defines.end()) {
    ADD_FAILURE() << name << " is not defined";
    return NAN;
  }
  return std::stod(it->second);
}

TEST(CHeader, CarriesTheTrainingSetupAsNamedConstants) {
  const TrainingSetup t = hexarotor();
  const std::string header = c_header(small_policy(), &t);
  const auto d = defines_of(header);
  EXPECT_EQ(number_of(d, "RECOIL_TRAINING_SCENARIO_RECORDED"), 1);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_AIRFRAME_MASS_KG"), 2.0);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_AIRFRAME_HOVER_THRUST_N"), 19.62);  // 2 x 9.81
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_AIRFRAME_INERTIA_Y_KG_M2"), 0.03);
  EXPECT_EQ(number_of(d, "RECOIL_ROTOR_COUNT"), 6);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_ROTOR_MAX_THRUST_N"), 10.0);  // 1e-5 x 1000^2
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_ROTOR_TIME_CONSTANT_S"), 0.02);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_RATE_LOOP_DT_S"), 0.005);  // 0.02 s / 4 sub-steps
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_RATE_LOOP_KP_PER_S"), 40.0);
  EXPECT_EQ(d.count("RECOIL_RATE_LOOP_MODE"), 0u);  // a text setting is a comment, not a constant
  EXPECT_NE(header.find("mode = \"fast\": a text setting"), std::string::npos);
  EXPECT_NE(header.find("P gain (rad/s^2 per rad/s)"), std::string::npos);  // plain ASCII in the header
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_TRIGGER_LEVEL"), 2.0);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_LEAD_TIME_S"), 0.8);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_LEAD_JITTER_S"), 0.01);
  EXPECT_EQ(number_of(d, "RECOIL_ACTION_LATENCY_MIN_STEPS"), 1);
  EXPECT_EQ(number_of(d, "RECOIL_ACTION_LATENCY_MAX_STEPS"), 3);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_TRAINED_INITIAL_PITCH_RAD"), 0.2);
  EXPECT_DOUBLE_EQ(number_of(d, "RECOIL_TRAINED_INITIAL_YAW_RAD"), 0.3);
  EXPECT_EQ(d.at("RECOIL_ROTOR_SPINS"), "{ 1.0, -1.0, 1.0, -1.0, 1.0, -1.0 }");
  EXPECT_EQ(number_of(d, "RECOIL_POLICY_HISTORY_STEPS"), 1);
  EXPECT_NE(header.find("with --set airframe.mass_kg=2,"), std::string::npos);
  EXPECT_NE(header.find("trigger 'countdown' configured {level = 2.0}; disturbance 'recoil_impulse'"),
            std::string::npos);
}

TEST(CHeader, WithoutTheTrainingSetupSaysSoAndDefinesNoneOfItsValues) {
  const std::string header = c_header(small_policy(), nullptr);
  const auto d = defines_of(header);
  EXPECT_EQ(number_of(d, "RECOIL_TRAINING_SCENARIO_RECORDED"), 0);
  EXPECT_NE(header.find("NOT RECORDED in policy.pt"), std::string::npos);
  for (const auto& [name, value] : d)
    for (const char* prefix : {"RECOIL_AIRFRAME_", "RECOIL_ROTOR_", "RECOIL_RATE_LOOP_", "RECOIL_LEAD_", "RECOIL_TRAINED_"})
      EXPECT_NE(name.rfind(prefix, 0), 0u) << name << " defined without a training setup";
  // What the policy file records is still named.
  EXPECT_NE(header.find("Recorded in the policy file: trigger 'countdown' configured {level = 2.0}"), std::string::npos);
}

TEST(Px4Module, ListsThePx4BuildFilesAndSaysItIsNotCompiledHere) {
  const TrainingSetup t = hexarotor();
  std::map<std::string, std::string> files;
  for (const auto& [name, text] : px4_module_files(small_policy(), &t)) files[name] = text;
  for (const char* name : {"README.md", "RecoilPolicy.hpp", "RecoilPolicy.cpp", "recoil_px4_observation.h",
                           "recoil_px4_observation.c", "CMakeLists.txt", "Kconfig", "msg/RecoilTrigger.msg"})
    EXPECT_EQ(files.count(name), 1u) << name;
  EXPECT_NE(files["README.md"].find("**Not compiled here.**"), std::string::npos);
  EXPECT_NE(files["README.md"].find("mass 2 kg, hover thrust 19.62 N, lead time T_t 0.8 s"), std::string::npos);
  const std::string bare_readme = px4_module_files(small_policy(), nullptr).front().second;
  EXPECT_NE(bare_readme.find("does not carry the airframe"), std::string::npos);
}

}  // namespace
}  // namespace recoil::deploy
