// The exported C and ONNX compute what libtorch computes: on >= 10 000
// observations from real rollouts (each policy flying the training scenario,
// with randomised initial states and shots), the actions of the compiled
// recoil_policy.c and of policy.onnx run by a stock ONNX runtime
// (onnxruntime-web under node) are within 1e-5 of the `mlp` plugin's, for the
// shipped policies and for briefly trained ones with history frames, other
// activations, no normaliser and three hidden layers.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>

#include <gtest/gtest.h>

#include "deploy_support.hpp"
#include "recoil/deploy/export.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/trainer.hpp"

#ifndef RECOIL_NODE
#error "RECOIL_NODE must name the node executable"
#endif

namespace recoil::test {
namespace {

constexpr double kTolerance = 1e-5;
constexpr double kOutputGain = 10.0;
constexpr uint32_t kRolloutEnvs = 16, kRolloutSteps = 640;  // 10 240 observations
const char* const kTrainScenario = "scenarios/train_it_policy.toml";

// A fresh folder per test (tests run in parallel).
std::string test_folder(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return scratch_folder(std::string(info->test_suite_name()) + "." + info->name() + "/" + name);
}

struct Case {
  std::string policy_file;
  uint32_t history_steps = 0;
};

// A policy trained for two epochs on the IT training scenario: real
// normaliser statistics, weights moved away from their initialisation.
Case trained_policy(const std::string& name, uint32_t history_steps, const std::vector<std::string>& train) {
  const std::string folder = test_folder("train_" + name);
  std::vector<std::string> overrides = {"scenario.envs=64", "scenario.threads=2", "train.epochs=2",
                                        "observation.history_steps=" + std::to_string(history_steps)};
  overrides.insert(overrides.end(), train.begin(), train.end());
  const Scenario scenario = load_scenario(source_path(kTrainScenario), overrides);
  PluginRegistry registry({RECOIL_PLUGIN_DIR});
  learning::TrainOptions options;
  options.out_dir = folder;
  options.progress = false;
  learning::train(scenario, registry, options);
  // Two epochs leave the output layer near its 0.01-scaled initialisation,
  // actions of a few hundredths; its weights scaled up, they span [-1, 1] as
  // a trained policy's do, so that errors of the export show at full size.
  learning::PolicyFile policy = learning::load_policy_file(folder + "/policy.pt");
  {
    torch::NoGradGuard no_grad;
    const size_t last = policy.actor->layers() - 1;
    policy.actor->weight(last).mul_(kOutputGain);
  }
  const std::string path = folder + "/policy_scaled.pt";
  learning::save_policy_file(path, policy.description, policy.actor, policy.observation_mean,
                             policy.observation_variance);
  return {path, history_steps};
}

Case shipped(const std::string& file) { return {source_path("scenarios/policies/" + file), 0}; }

RolloutSamples samples_for(const Case& c) {
  return mlp_rollout(source_path(kTrainScenario), c.policy_file, kRolloutSteps,
                     {"scenario.envs=" + std::to_string(kRolloutEnvs), "scenario.threads=2",
                      "observation.history_steps=" + std::to_string(c.history_steps)});
}

std::string export_to(const Case& c, const std::string& name, deploy::ExportFormat format) {
  const std::string dir = test_folder("export_" + name);
  deploy::ExportRequest request;
  request.policy_file = c.policy_file;
  request.out_dir = dir;
  request.formats = {format};
  deploy::export_policy(request);
  return dir;
}

struct Comparison {
  double max_abs_diff = 0;
  size_t unclamped = 0;  // action entries strictly inside (-1, 1): where the comparison has teeth
  double spread = 0;     // largest minus smallest libtorch action entry
};

Comparison compare(const RolloutSamples& s, const std::vector<float>& actions) {
  Comparison c;
  float lo = 1, hi = -1;
  for (size_t k = 0; k < s.actions.size(); ++k) {
    c.max_abs_diff = std::max(c.max_abs_diff, std::abs(static_cast<double>(actions[k]) - s.actions[k]));
    if (!std::isfinite(actions[k])) c.max_abs_diff = INFINITY;
    c.unclamped += std::abs(s.actions[k]) < 1.0f;
    lo = std::min(lo, s.actions[k]);
    hi = std::max(hi, s.actions[k]);
  }
  c.spread = hi - lo;
  return c;
}

void expect_meaningful(const RolloutSamples& s, const Comparison& c) {
  ASSERT_GE(s.count(), 10000u);
  // Most action entries are not clamped and they vary: a wrong network cannot hide.
  EXPECT_GT(c.unclamped, s.actions.size() / 2);
  EXPECT_GT(c.spread, 0.3);
}

void expect_c_matches_libtorch(const Case& policy, const RolloutSamples& s, const std::string& name) {
  const std::string dir = export_to(policy, name, deploy::ExportFormat::c);
  const CompiledPolicy compiled(dir);
  std::vector<float> actions(s.actions.size());
  for (size_t k = 0; k < s.count(); ++k)
    compiled.act(&s.observations[k * s.observation_size], &actions[3 * k]);
  const Comparison c = compare(s, actions);
  std::cout << name << ": C vs libtorch on " << s.count() << " observations: max |diff| " << c.max_abs_diff
            << ", unclamped entries " << c.unclamped << " of " << s.actions.size() << ", libtorch actions span "
            << c.spread << "\n";
  expect_meaningful(s, c);
  EXPECT_LE(c.max_abs_diff, kTolerance);
}

std::vector<float> run_onnx(const std::string& model, const RolloutSamples& s, const std::string& dir) {
  const std::string observations = dir + "/observations.f32", actions = dir + "/actions.f32";
  {
    std::ofstream out(observations, std::ios::binary);
    out.write(reinterpret_cast<const char*>(s.observations.data()),
              static_cast<std::streamsize>(s.observations.size() * sizeof(float)));
  }
  const std::string command = std::string(RECOIL_NODE) + " '" + source_path("tools/deploy/run_onnx.mjs") + "' '" +
                              model + "' '" + observations + "' " + std::to_string(s.count()) + " '" + actions + "'";
  if (std::system(command.c_str()) != 0)
    throw std::runtime_error("onnxruntime-web under node failed (tools/bootstrap.sh installs it): " + command);
  std::vector<float> result(s.actions.size());
  std::ifstream in(actions, std::ios::binary);
  in.read(reinterpret_cast<char*>(result.data()), static_cast<std::streamsize>(result.size() * sizeof(float)));
  if (in.gcount() != static_cast<std::streamsize>(result.size() * sizeof(float)))
    throw std::runtime_error(actions + ": expected " + std::to_string(result.size()) + " floats");
  return result;
}

void expect_onnx_matches_libtorch(const Case& policy, const RolloutSamples& s, const std::string& name) {
  const std::string dir = export_to(policy, name, deploy::ExportFormat::onnx);
  const Comparison c = compare(s, run_onnx(dir + "/policy.onnx", s, dir));
  std::cout << name << ": ONNX (onnxruntime-web) vs libtorch on " << s.count() << " observations: max |diff| "
            << c.max_abs_diff << "\n";
  expect_meaningful(s, c);
  EXPECT_LE(c.max_abs_diff, kTolerance);
}

Case two_history_frames() { return trained_policy("history2", 2, {}); }
Case tanh_raw_one_history_frame() {
  return trained_policy("tanh_raw", 1,
                        {"train.activation=\"tanh\"", "train.normalize_observation=false", "train.hidden_sizes=[32, 48]"});
}
Case relu_three_layers() { return trained_policy("relu3", 0, {"train.activation=\"relu\"", "train.hidden_sizes=[16, 24, 8]"}); }

TEST(ExportedC, MatchesLibtorchOnRolloutsOfTheShippedItPolicy) {
  const Case policy = shipped("it_policy.pt");
  expect_c_matches_libtorch(policy, samples_for(policy), "it_c");
}

// Nominal never observed a trigger: the export masks o_t, which the scenario sets.
TEST(ExportedC, MatchesLibtorchOnRolloutsOfTheShippedNominalPolicyWithItsTriggerMasked) {
  const Case policy = shipped("nominal.pt");
  expect_c_matches_libtorch(policy, samples_for(policy), "nominal_c");
}

TEST(ExportedOnnx, StockRuntimeMatchesLibtorchOnRolloutsOfTheShippedItPolicy) {
  const Case policy = shipped("it_policy.pt");
  expect_onnx_matches_libtorch(policy, samples_for(policy), "it_onnx");
}

TEST(ExportedOnnx, StockRuntimeMatchesLibtorchOnTheShippedNominalPolicyWithItsTriggerMasked) {
  const Case policy = shipped("nominal.pt");
  expect_onnx_matches_libtorch(policy, samples_for(policy), "nominal_onnx");
}

// The briefly trained policies: one training each, checked in both formats.
TEST(ExportedCAndOnnx, MatchLibtorchForAPolicyWithTwoHistoryFrames) {
  const Case policy = two_history_frames();
  const RolloutSamples samples = samples_for(policy);
  expect_c_matches_libtorch(policy, samples, "history2_c");
  expect_onnx_matches_libtorch(policy, samples, "history2_onnx");
}

TEST(ExportedCAndOnnx, MatchLibtorchForATanhPolicyWithoutNormaliserAndOneHistoryFrame) {
  const Case policy = tanh_raw_one_history_frame();
  const RolloutSamples samples = samples_for(policy);
  expect_c_matches_libtorch(policy, samples, "tanh_raw_c");
  expect_onnx_matches_libtorch(policy, samples, "tanh_raw_onnx");
}

TEST(ExportedCAndOnnx, MatchLibtorchForAReluPolicyWithThreeHiddenLayers) {
  const Case policy = relu_three_layers();
  const RolloutSamples samples = samples_for(policy);
  expect_c_matches_libtorch(policy, samples, "relu3_c");
  expect_onnx_matches_libtorch(policy, samples, "relu3_onnx");
}

}  // namespace
}  // namespace recoil::test
