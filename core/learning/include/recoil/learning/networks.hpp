// The actor and critic: separate MLPs (no shared trunk), and the Gaussian
// policy's state-independent log standard deviation. Also the observation
// normalisation, shared by the trainer and the `mlp` plugin so the two cannot
// disagree.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include "recoil/learning/activation.hpp"

namespace recoil::learning {

// Fully connected layers y = x Wᵀ + b (W is [out, in], as torch::nn::Linear),
// the activation after every hidden layer, none after the output layer.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t inputs, std::vector<int64_t> hidden_sizes, int64_t outputs, Activation activation);

  torch::Tensor forward(const torch::Tensor& input);  // differentiable

  // torch::nn::Linear's default, drawn from `generator` so that runs repeat:
  // W, b ~ U(±1/sqrt(fan_in)). The output layer's weights are then scaled by
  // `output_scale` (0.01 for the actor: the first policy commands ≈ hover).
  void initialize(at::Generator& generator, double output_scale);

  int64_t inputs() const { return inputs_; }
  int64_t outputs() const { return outputs_; }
  const std::vector<int64_t>& hidden_sizes() const { return hidden_sizes_; }
  Activation activation() const { return activation_; }
  size_t layers() const { return weights_.size(); }
  const torch::Tensor& weight(size_t layer) const { return weights_[layer]; }
  const torch::Tensor& bias(size_t layer) const { return biases_[layer]; }

 private:
  int64_t inputs_, outputs_;
  std::vector<int64_t> hidden_sizes_;
  Activation activation_;
  std::vector<torch::Tensor> weights_, biases_;
};
TORCH_MODULE(Mlp);

// Copies `from`'s weights into `to`, in place and without autograd; both of one shape.
void copy_weights_into(Mlp& to, const Mlp& from);

// A new MLP of the same shape holding a copy of `mlp`'s weights (its own storage).
Mlp copy_of(const Mlp& mlp);

// One step of an exponential moving average of the weights, in place and
// without autograd: average ← average + share · (current − average), weight
// by weight (torch's lerp, which gives `current` exactly at share 1). Both
// of one shape; share in (0, 1].
void move_average_towards(Mlp& average, const Mlp& current, double share);

// Applies the activation in place.
void activate_(torch::Tensor& x, Activation activation);

// Forward passes without autograd into buffers allocated once for a fixed
// batch size: nothing is allocated per call.
class MlpInference {
 public:
  MlpInference(Mlp mlp, int64_t rows);
  // input [rows, inputs] (float, contiguous) → the output buffer [rows, outputs].
  const torch::Tensor& run(const torch::Tensor& input);
  int64_t rows() const { return rows_; }

 private:
  Mlp mlp_;
  int64_t rows_;
  std::vector<torch::Tensor> layer_outputs_;
};

// clamp((x − mean) / sqrt(var + ε), ±clip), per observation entry, in float.
// An entry with inv_std 0 and mean 0 always reads 0 (a masked input).
inline constexpr double kNormalizationEpsilon = 1e-5;

struct ObservationNormalization {
  torch::Tensor mean, inv_std;  // float [observation_size]
  double clip = 5.0;

  static ObservationNormalization identity(int64_t size);
  static ObservationNormalization from_statistics(const std::vector<double>& mean, const std::vector<double>& variance,
                                                  double clip);
  // Zeroes one entry's input whatever its value (a policy that never observed it).
  void mask_entry(int64_t index);
  // out = normalise(raw); both [rows, observation_size], out preallocated.
  void apply(const torch::Tensor& raw, torch::Tensor& out) const;
};

// The actor's mean MLP, the critic MLP and the log std, in one module so the
// optimiser and the checkpoint see every parameter.
class ActorCriticImpl : public torch::nn::Module {
 public:
  // critic_input_size: the observation's, or more when the critic reads
  // privileged facts after it (train.privileged_critic); 0 = the observation's.
  ActorCriticImpl(int64_t observation_size, int64_t action_size, const std::vector<int64_t>& hidden_sizes,
                  Activation activation, double initial_log_std, int64_t critic_input_size = 0);
  void initialize(at::Generator& generator);

  Mlp actor{nullptr};
  Mlp critic{nullptr};
  torch::Tensor log_std;  // [action_size]
};
TORCH_MODULE(ActorCritic);

}  // namespace recoil::learning
