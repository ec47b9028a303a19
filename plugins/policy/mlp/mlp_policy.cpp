// policy "mlp": flies a policy trained by `recoil train` (its policy.pt).
//
// Keys: file     the policy file, relative to the scenario's folder
//                (e.g. "policies/it_policy.pt"); required.
//       threads  libtorch threads for inference; 0 leaves libtorch's setting.
//
// The deterministic mean action μ(o) of the Gaussian policy, clamped to
// [-1, 1], for the whole batch in one libtorch call per layer, under
// c10::InferenceMode and into buffers allocated once. Observations are
// normalised with the statistics stored in the file. A policy trained without
// a trigger reads o_t as 0 whatever the scenario's trigger says (policy_file.hpp).
// Refuses a file whose observation size or policy rate differ from the
// scenario's: the same numbers would mean something else. Another action
// scaling than the file's is flown (the actions then command other rates and
// thrusts): `recoil eval` flies a policy with its own scaling unless told
// otherwise, and warns when it is told otherwise.
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>
#include <torch/utils.h>

#include "recoil/checked_config.hpp"
#include "recoil/learning/networks.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/sdk.hpp"

namespace {

using recoil::learning::MlpInference;
using recoil::learning::ObservationNormalization;
using recoil::learning::PolicyFile;

const recoil_config_key kKeys[] = {
    {"file", RECOIL_VALUE_STRING, 0.0, "", 0.0, 0.0, "policy file written by `recoil train` (relative to the scenario)"},
    {"threads", RECOIL_VALUE_INTEGER, 0.0, "", 0.0, 256.0, "libtorch threads for inference (0: leave as is)"},
};

std::string number_text(double value) { return recoil::plugins::number_text(value); }

void check_same(const std::string& path, const char* what, double in_file, double in_scenario) {
  if (std::abs(in_file - in_scenario) > 1e-9 * std::max(1.0, std::abs(in_file)))
    throw std::invalid_argument(path + ": the policy was trained with " + what + " = " + number_text(in_file) +
                                ", this scenario has " + number_text(in_scenario) + " (fly it with " + what + " = " +
                                number_text(in_file) + ": recoil eval --policy-set NAME:" + what + "=" +
                                number_text(in_file) + ", or set = [\"" + what + "=" + number_text(in_file) +
                                "\"] in its [[eval.policy]])");
}

class MlpPolicy {
 public:
  MlpPolicy(const recoil::sdk::Config& config, const recoil_setup& setup) {
    const std::string file = config.text("file");
    if (file.empty())
      throw std::invalid_argument("config key 'file' must name a policy file (the policy.pt written by `recoil train`)");
    std::filesystem::path path(file);
    if (path.is_relative() && !config.base_dir().empty()) path = std::filesystem::path(config.base_dir()) / path;
    path_ = path.lexically_normal().string();

    policy_ = recoil::learning::load_policy_file(path_);  // PolicyFileError names the file and the problem
    const auto& d = policy_.description;
    if (static_cast<int64_t>(setup.observation_size) != d.observation_size)
      throw std::invalid_argument(path_ + ": the policy observes " + std::to_string(d.observation_size) +
                                  " floats (history_steps " + std::to_string(d.history_steps) +
                                  "), this scenario gives " + std::to_string(setup.observation_size) +
                                  " (observation.history_steps " +
                                  std::to_string(setup.observation_size / RECOIL_OBS_FRAME_SIZE - 1) + ")");
    if (setup.action_size != RECOIL_ACTION_SIZE) throw std::invalid_argument("setup.action_size must be 3");
    check_same(path_, "timing.policy_dt_s", d.policy_dt_s, setup.policy_dt_s);

    const int64_t threads = recoil::plugins::checked_integer(config, kKeys, "threads");
    if (threads > 0) torch::set_num_threads(static_cast<int>(threads));
    for (auto& parameter : policy_.actor->parameters()) parameter.requires_grad_(false);
    normalization_ = recoil::learning::policy_normalization(policy_);
    allocate(setup.num_envs);
  }

  void reset(const recoil_batch&, const uint32_t*, uint32_t) {}

  // Not const: the workspace is reused. Policies are stepped from one thread.
  void step(const recoil_batch& batch) {
    if (batch.observation_size != static_cast<uint32_t>(policy_.description.observation_size))
      throw std::invalid_argument("batch.observation_size " + std::to_string(batch.observation_size) +
                                  " differs from the policy's " + std::to_string(policy_.description.observation_size));
    if (batch.count == 0) return;
    if (!inference_ || inference_->rows() != batch.count) allocate(batch.count);
    c10::InferenceMode inference;
    const int64_t rows = batch.count;
    const torch::Tensor observation = torch::from_blob(const_cast<float*>(batch.observation),
                                                       {rows, static_cast<int64_t>(batch.observation_size)});
    normalization_.apply(observation, normalized_);
    const torch::Tensor& mean = inference_->run(normalized_);
    torch::Tensor action = torch::from_blob(batch.action, {rows, static_cast<int64_t>(RECOIL_ACTION_SIZE)});
    at::clamp_out(action, mean, -1.0, 1.0);
  }

 private:
  void allocate(uint32_t rows) {
    c10::InferenceMode inference;
    inference_ = std::make_unique<MlpInference>(policy_.actor, rows);
    normalized_ = torch::empty({static_cast<int64_t>(rows), policy_.description.observation_size});
  }

  std::string path_;
  PolicyFile policy_;
  ObservationNormalization normalization_;
  std::unique_ptr<MlpInference> inference_;
  torch::Tensor normalized_;
};

}  // namespace

RECOIL_PLUGIN(MlpPolicy, RECOIL_KIND_POLICY, "mlp", "1.0.0",
              "a policy trained by `recoil train` (policy.pt), deterministic mean action, libtorch", kKeys, 0)
