// Every rotor of the airframe flown: a hexacopter's rollout records six rotor
// speeds (checked against the hand-computed hover speed), and its replay data,
// page and recording carry the six rotors where airframe.rotors puts them.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "recoil/core/input_file.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation_run.hpp"
#include "recoil/pipeline/replay_input.hpp"
#include "recoil/pipeline/rollout.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::ScratchDir;

std::vector<std::string> cells_of(const std::string& line) { return recoil::csv_cells(line); }

// hex_x_one_shot from rest at the set point, 20 steps (0.2 s) before any shot.
recoil::Scenario still_hex() {
  return recoil::load_scenario(recoil::test::source_path("scenarios/hex_x_one_shot.toml"),
                               {"scenario.envs=2", "timing.episode_steps=20", "initial.position_m=[0, 0, 0]",
                                "initial.attitude_rad=[0, 0, 0]"});
}

TEST(RotorColumns, AHexRolloutRecordsSixRotorSpeedsAtTheHandComputedHoverSpeed) {
  ScratchDir dir("hex");
  recoil::PluginRegistry registry = recoil::test::registry();
  const recoil::Scenario scenario = still_hex();
  ASSERT_EQ(scenario.airframe.rotor_count(), 6u);
  recoil::run_rollout(scenario, registry, dir.str(), {.progress = false});

  std::ifstream in(dir.str() + "/timeseries.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = cells_of(line);
  ASSERT_EQ(header.size(), 30u);  // 24 columns, then rotor_1 … rotor_6
  for (int k = 0; k < 6; ++k) EXPECT_EQ(header[24 + k], "rotor_" + std::to_string(k + 1));
  EXPECT_EQ(line, recoil::timeseries_columns(6));

  // Hover in still air: each rotor carries m g / 6, so Ω = sqrt(m g / (6 c_f))
  // = sqrt(3.1 × 9.81 / (6 × 2.5e-5)) = 450.2666 rad/s (ideal rotors: the command itself).
  const double hover_rad_s = std::sqrt(3.1 * 9.81 / (6 * 2.5e-5));
  EXPECT_NEAR(hover_rad_s, 450.2666, 1e-4);
  size_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = cells_of(line);
    ASSERT_EQ(cells.size(), 30u) << line;
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(std::stod(cells[24 + k]), hover_rad_s, 1e-6) << "rotor " << k + 1 << ": " << line;
    ++rows;
  }
  EXPECT_EQ(rows, 40u);  // 2 environments × 20 steps

  // The data dictionary names the six columns, no seventh.
  std::ifstream columns_md(dir.str() + "/columns.md");
  const std::string dictionary((std::istreambuf_iterator<char>(columns_md)), std::istreambuf_iterator<char>());
  EXPECT_NE(dictionary.find("| `rotor_6` | rad/s |"), std::string::npos);
  EXPECT_EQ(dictionary.find("`rotor_7`"), std::string::npos);
}

TEST(RotorColumns, AHexReplayCarriesSixRotorsWhereTheLayoutPutsThem) {
  ScratchDir dir("hex");
  recoil::PluginRegistry registry = recoil::test::registry();
  recoil::run_rollout(still_hex(), registry, dir.str(), {.progress = false, .mcap = true});

  // Read back from the folder: the rows' six speeds and hex_x's six rotors,
  // rotor k at 30° + 60° (k − 1) from body x, 0.28 m out, spins +1, −1, ….
  const recoil::ReplayData data = recoil::read_run_folder(dir.str());
  ASSERT_FALSE(data.tracks.empty());
  EXPECT_EQ(data.tracks[0].rows[0].rotor_speed_rad_s.size(), 6u);
  const recoil::ReplayAirframe airframe = recoil::airframe_of_policy(data, 0);
  ASSERT_EQ(airframe.rotor_count(), 6u);
  for (int k = 0; k < 6; ++k) {
    const double angle = M_PI / 6 + k * M_PI / 3;
    EXPECT_NEAR(airframe.rotor_position_m[3 * k], 0.28 * std::cos(angle), 1e-12) << k;
    EXPECT_NEAR(airframe.rotor_position_m[3 * k + 1], 0.28 * std::sin(angle), 1e-12) << k;
    EXPECT_EQ(airframe.rotor_spin[k], k % 2 == 0 ? 1.0 : -1.0) << k;
  }

  // The page's data block: six rotor channels and the six rotors, [x, y, z, spin] each.
  EXPECT_EQ(recoil::replay_rotor_channels(data), 6u);
  std::string json;
  recoil::append_airframes_json(json, data);
  EXPECT_EQ(std::count(json.begin(), json.end(), '['), 2 + 6) << json;  // the list, the rotor list, six rotors
  EXPECT_EQ(json.rfind(",\"airframes\":[{\"rotors\":[[0.2424871130596428", 0), 0u) << json;
  EXPECT_NE(json.find(",0,-1]]}]"), std::string::npos) << json;  // rotor 6: z 0, spin −1

  // The recording's airframe entity lists six rotors, rotor 6 at −30°, spin −1.
  std::ifstream mcap(dir.str() + "/episodes.mcap", std::ios::binary);
  const std::string recording((std::istreambuf_iterator<char>(mcap)), std::istreambuf_iterator<char>());
  EXPECT_NE(recording.find(R"("key":"rotors","value":"6")"), std::string::npos);
  EXPECT_NE(recording.find(R"("key":"rotor_6","value":"0.242487 -0.14 0 spin -1")"), std::string::npos);
  EXPECT_EQ(recording.find(R"("key":"rotor_7")"), std::string::npos);
}

}  // namespace

namespace {

// The column rule of an eval whose policies fly different airframes (a policy
// flown with its own airframe): columns for the most rotors, and the rows of
// an airframe with fewer end in empty cells. The replay draws each its own.
TEST(RotorColumns, AnEvalOfAQuadrotorAndAHexacopterHasSixRotorColumnsAndEmptyCellsForTheQuadrotor) {
  ScratchDir dir("mixed");
  ::setenv("RECOIL_PLUGIN_PATH", recoil::test::builtin_plugin_dir().c_str(), 1);  // eval finds its plugins by path
  const recoil::pipeline::ScenarioSource source(recoil::test::source_path("scenarios/hover_one_shot.toml"),
                                                {"timing.episode_steps=30"});
  recoil::pipeline::EvalRequest request;
  request.out_dir = dir.str();
  request.config.episodes = 2;
  request.figures = false;
  for (const char* name : {"quad", "hex"}) {
    recoil::pipeline::PolicyChoice choice;
    choice.name = name;
    choice.source = recoil::pipeline::PolicySource::plugin;
    choice.path = "position_hold";
    if (std::string(name) == "hex")  // what --policy-set refuses, as a policy's own airframe would set it
      choice.settings.push_back(recoil::pipeline::parse_setting("airframe.rotors=hex_x", "test"));
    request.config.policies.push_back(choice);
  }
  recoil::pipeline::run_evaluation(source, request);

  std::ifstream in(dir.str() + "/timeseries.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "policy," + recoil::timeseries_columns(6));
  size_t quad_rows = 0, hex_rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = cells_of(line);
    ASSERT_EQ(cells.size(), 31u) << line;
    const bool quad = cells[0] == "quad";
    for (size_t k = 25; k < 31; ++k) EXPECT_EQ(cells[k].empty(), quad && k >= 29) << line;
    ++(quad ? quad_rows : hex_rows);
  }
  EXPECT_EQ(quad_rows, 60u);
  EXPECT_EQ(hex_rows, 60u);

  const recoil::ReplayData data = recoil::read_run_folder(dir.str());
  ASSERT_EQ(data.policies.size(), 2u);
  EXPECT_EQ(recoil::airframe_of_policy(data, 0).rotor_count(), 4u);
  EXPECT_EQ(recoil::airframe_of_policy(data, 1).rotor_count(), 6u);
  EXPECT_EQ(data.tracks[0].rows[0].rotor_speed_rad_s.size(), data.policies[data.tracks[0].policy] == "quad" ? 4u : 6u);
}

}  // namespace
