#include "recoil/learning/networks.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ATen/ATen.h>
#include <torch/nn/init.h>
#include <torch/utils.h>

namespace recoil::learning {

MlpImpl::MlpImpl(int64_t inputs, std::vector<int64_t> hidden_sizes, int64_t outputs, Activation activation)
    : inputs_(inputs), outputs_(outputs), hidden_sizes_(std::move(hidden_sizes)), activation_(activation) {
  if (inputs < 1 || outputs < 1) throw std::invalid_argument("MLP: inputs and outputs must be >= 1");
  int64_t previous = inputs;
  std::vector<int64_t> widths = hidden_sizes_;
  widths.push_back(outputs);
  for (size_t layer = 0; layer < widths.size(); ++layer) {
    if (widths[layer] < 1) throw std::invalid_argument("MLP: layer widths must be >= 1");
    weights_.push_back(register_parameter("weight" + std::to_string(layer), torch::zeros({widths[layer], previous})));
    biases_.push_back(register_parameter("bias" + std::to_string(layer), torch::zeros({widths[layer]})));
    previous = widths[layer];
  }
}

void copy_weights_into(Mlp& to, const Mlp& from) {
  torch::NoGradGuard no_grad;
  const auto source = from->parameters();
  auto target = to->parameters();
  for (size_t i = 0; i < target.size(); ++i) target[i].copy_(source[i]);
}

Mlp copy_of(const Mlp& mlp) {
  Mlp copy(mlp->inputs(), mlp->hidden_sizes(), mlp->outputs(), mlp->activation());
  copy_weights_into(copy, mlp);
  return copy;
}

void move_average_towards(Mlp& average, const Mlp& current, double share) {
  if (!(share > 0.0 && share <= 1.0)) throw std::invalid_argument("move_average_towards: share must be in (0, 1]");
  auto to = average->parameters();
  const auto from = current->parameters();
  if (to.size() != from.size()) throw std::invalid_argument("move_average_towards: the MLPs differ in their layers");
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < to.size(); ++i) {
    if (!to[i].sizes().equals(from[i].sizes()))
      throw std::invalid_argument("move_average_towards: the MLPs differ in their layer sizes");
    to[i].lerp_(from[i], share);
  }
}

void activate_(torch::Tensor& x, Activation activation) {
  switch (activation) {
    case Activation::elu: at::elu_(x); return;
    case Activation::relu: at::relu_(x); return;
    case Activation::tanh: at::tanh_(x); return;
  }
}

torch::Tensor MlpImpl::forward(const torch::Tensor& input) {
  torch::Tensor x = input;
  for (size_t layer = 0; layer < weights_.size(); ++layer) {
    x = torch::addmm(biases_[layer], x, weights_[layer].t());
    if (layer + 1 < weights_.size()) {
      switch (activation_) {
        case Activation::elu: x = torch::elu(x); break;
        case Activation::relu: x = torch::relu(x); break;
        case Activation::tanh: x = torch::tanh(x); break;
      }
    }
  }
  return x;
}

void MlpImpl::initialize(at::Generator& generator, double output_scale) {
  torch::NoGradGuard no_grad;
  for (size_t layer = 0; layer < weights_.size(); ++layer) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(weights_[layer].size(1)));
    weights_[layer].uniform_(-bound, bound, generator);
    biases_[layer].uniform_(-bound, bound, generator);
  }
  weights_.back().mul_(output_scale);
}

MlpInference::MlpInference(Mlp mlp, int64_t rows) : mlp_(std::move(mlp)), rows_(rows) {
  torch::NoGradGuard no_grad;
  for (size_t layer = 0; layer < mlp_->layers(); ++layer)
    layer_outputs_.push_back(torch::empty({rows, mlp_->weight(layer).size(0)}));
}

const torch::Tensor& MlpInference::run(const torch::Tensor& input) {
  torch::NoGradGuard no_grad;
  if (input.dim() != 2 || input.size(0) != rows_ || input.size(1) != mlp_->inputs())
    throw std::invalid_argument("MLP inference: expected input [" + std::to_string(rows_) + ", " +
                                std::to_string(mlp_->inputs()) + "]");
  const torch::Tensor* x = &input;
  for (size_t layer = 0; layer < mlp_->layers(); ++layer) {
    torch::Tensor& out = layer_outputs_[layer];
    at::addmm_out(out, mlp_->bias(layer), *x, mlp_->weight(layer).t());
    if (layer + 1 < mlp_->layers()) activate_(out, mlp_->activation());
    x = &out;
  }
  return layer_outputs_.back();
}

ObservationNormalization ObservationNormalization::identity(int64_t size) {
  ObservationNormalization n;
  n.mean = torch::zeros({size});
  n.inv_std = torch::ones({size});
  n.clip = std::numeric_limits<double>::infinity();
  return n;
}

ObservationNormalization ObservationNormalization::from_statistics(const std::vector<double>& mean,
                                                                   const std::vector<double>& variance, double clip) {
  if (mean.size() != variance.size()) throw std::invalid_argument("normalisation: mean and variance sizes differ");
  const int64_t size = static_cast<int64_t>(mean.size());
  ObservationNormalization n;
  n.mean = torch::empty({size});
  n.inv_std = torch::empty({size});
  auto m = n.mean.accessor<float, 1>();
  auto s = n.inv_std.accessor<float, 1>();
  for (int64_t k = 0; k < size; ++k) {
    m[k] = static_cast<float>(mean[k]);
    s[k] = static_cast<float>(1.0 / std::sqrt(variance[k] + kNormalizationEpsilon));
  }
  n.clip = clip;
  return n;
}

void ObservationNormalization::mask_entry(int64_t index) {
  mean[index] = 0.0f;
  inv_std[index] = 0.0f;
}

void ObservationNormalization::apply(const torch::Tensor& raw, torch::Tensor& out) const {
  torch::NoGradGuard no_grad;
  at::sub_out(out, raw, mean);
  out.mul_(inv_std);
  if (std::isfinite(clip)) out.clamp_(-clip, clip);
}

ActorCriticImpl::ActorCriticImpl(int64_t observation_size, int64_t action_size,
                                 const std::vector<int64_t>& hidden_sizes, Activation activation,
                                 double initial_log_std, int64_t critic_input_size) {
  actor = register_module("actor", Mlp(observation_size, hidden_sizes, action_size, activation));
  critic = register_module(
      "critic", Mlp(critic_input_size > 0 ? critic_input_size : observation_size, hidden_sizes, 1, activation));
  log_std = register_parameter("log_std", torch::full({action_size}, initial_log_std));
}

void ActorCriticImpl::initialize(at::Generator& generator) {
  actor->initialize(generator, 0.01);
  critic->initialize(generator, 1.0);
}

}  // namespace recoil::learning
