// The one file of recoil_deploy that includes libtorch: policy.pt → plain arrays.
#include "recoil/deploy/dense_policy.hpp"

#include <cmath>

#include <torch/types.h>

#include "recoil/learning/policy_file.hpp"

namespace recoil::deploy {

namespace {

std::vector<float> floats_of(const torch::Tensor& tensor) {
  const torch::Tensor t = tensor.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
}

void check_finite(const std::vector<float>& values, const std::string& path, const std::string& what) {
  for (float v : values)
    if (!std::isfinite(v)) throw ExportError(path + ": " + what + " holds a non-finite number; nothing to export");
}

HiddenActivation convert(learning::Activation activation) {
  switch (activation) {
    case learning::Activation::elu: return HiddenActivation::elu;
    case learning::Activation::relu: return HiddenActivation::relu;
    case learning::Activation::tanh: return HiddenActivation::tanh;
  }
  throw ExportError("unknown activation");
}

}  // namespace

DensePolicy load_dense_policy(const std::string& path) {
  learning::PolicyFile file;
  try {
    file = learning::load_policy_file(path);
  } catch (const learning::PolicyFileError& e) {
    throw ExportError(e.what());
  } catch (const std::exception& e) {
    throw ExportError(path + ": not a readable policy file: " + e.what());
  }
  const learning::PolicyDescription& d = file.description;
  DensePolicy p;
  p.source_file = path;
  p.observation_size = d.observation_size;
  p.history_steps = d.history_steps;
  p.observes_trigger = d.observes_trigger;
  p.normalize_observation = d.normalize_observation;
  p.max_collective_thrust_n = d.max_collective_thrust_n;
  p.max_body_rate_rad_s = d.max_body_rate_rad_s;
  p.policy_dt_s = d.policy_dt_s;
  p.trained_on = d.trained_on;
  p.trigger_plugin = d.trigger_plugin;
  p.trigger_config_toml = d.trigger_config_toml;
  p.disturbance_plugin = d.disturbance_plugin;
  p.activation = convert(d.activation);
  for (double value : {d.max_collective_thrust_n, d.max_body_rate_rad_s, d.policy_dt_s})
    if (!(std::isfinite(value) && value > 0))
      throw ExportError(path + ": the action scaling and policy rate must be finite and > 0");

  // Exactly the normalisation the `mlp` plugin applies (trigger masked included).
  const learning::ObservationNormalization n = learning::policy_normalization(file);
  p.input_mean = floats_of(n.mean);
  p.input_inv_std = floats_of(n.inv_std);
  p.clip = static_cast<float>(n.clip);
  check_finite(p.input_mean, path, "the observation mean");
  check_finite(p.input_inv_std, path, "the observation scale");

  const learning::Mlp& actor = file.actor;
  for (size_t layer = 0; layer < actor->layers(); ++layer) {
    DenseLayer dense;
    dense.outputs = actor->weight(layer).size(0);
    dense.inputs = actor->weight(layer).size(1);
    dense.weight = floats_of(actor->weight(layer));
    dense.bias = floats_of(actor->bias(layer));
    check_finite(dense.weight, path, "layer " + std::to_string(layer) + "'s weights");
    check_finite(dense.bias, path, "layer " + std::to_string(layer) + "'s biases");
    p.layers.push_back(std::move(dense));
  }
  if (p.layers.empty() || p.layers.front().inputs != p.observation_size || p.layers.back().outputs != 3)
    throw ExportError(path + ": the actor's shape does not match its observation and action sizes");
  return p;
}

}  // namespace recoil::deploy
