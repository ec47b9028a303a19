// A trained policy as plain arrays: what the C and ONNX writers need, with no
// libtorch type. Read from a policy.pt, the numbers are exactly those the
// `mlp` plugin computes with (float32 weights, the normaliser's float mean and
// 1 / sqrt(var + 1e-5), the trigger entries masked for a policy trained
// without one).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace recoil::deploy {

class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class HiddenActivation { elu, relu, tanh };

inline const char* activation_name(HiddenActivation activation) {
  switch (activation) {
    case HiddenActivation::elu: return "elu";
    case HiddenActivation::relu: return "relu";
    case HiddenActivation::tanh: return "tanh";
  }
  return "unknown";
}

// y = W x + b, W row-major [outputs][inputs] (torch::nn::Linear's layout).
struct DenseLayer {
  int64_t inputs = 0, outputs = 0;
  std::vector<float> weight, bias;
};

struct DensePolicy {
  std::string source_file;  // the policy.pt, as given
  int64_t observation_size = 0, history_steps = 0;
  bool observes_trigger = true;
  bool normalize_observation = true;
  double max_collective_thrust_n = 0, max_body_rate_rad_s = 0, policy_dt_s = 0;
  std::string trained_on;
  // What the file records of its training ("" when not recorded): the
  // trigger, its resolved configuration (TOML) and the disturbance plugins.
  std::string trigger_plugin, trigger_config_toml, disturbance_plugin;
  // Normaliser: z = clamp((o - mean) * inv_std, ±clip); clip = +inf when the
  // policy reads raw observations. A masked entry has mean 0 and inv_std 0.
  std::vector<float> input_mean, input_inv_std;
  float clip = 0;
  HiddenActivation activation = HiddenActivation::elu;
  std::vector<DenseLayer> layers;  // the last one is the output layer (3 actions, no activation)

  bool entry_masked(int64_t index) const { return input_mean[index] == 0.0f && input_inv_std[index] == 0.0f; }
};

// Reads a policy file written by `recoil train` (dense_policy.cpp, the one
// file of recoil_deploy that includes libtorch). Every problem (missing,
// not a policy, corrupt, truncated, non-finite numbers) is an ExportError
// that names the file.
DensePolicy load_dense_policy(const std::string& path);

}  // namespace recoil::deploy
