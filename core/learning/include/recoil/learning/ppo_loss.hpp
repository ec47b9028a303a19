// The PPO objective (Schulman et al. 2017) as rl_games computes it, for a
// diagonal Gaussian policy with a state-independent log std.
//
// Action distribution: a ~ N(μ(o), σ²) per action; the environment receives
// clamp(a, −1, 1) (VecEnv clamps), while the log-probability is that of the
// unclipped sample a — rl_games' choice: the density stays smooth and the
// clipping is part of the environment. The bounds loss keeps μ inside the
// action box so that clipping does not swallow the policy's intent.
//
//   ratio    = exp(neglogp_old − neglogp)
//   policy   = mean(max(−A ratio, −A clamp(ratio, 1 ± ε)))
//   value    = mean(max((v − R)², (v_old + clamp(v − v_old, ±ε) − R)²))   (clipped; plain (v − R)² if not)
//   entropy  = mean(Σ_k (½ + ½ log 2π + log σ_k))
//   bounds   = mean(Σ_k relu(μ_k − b)² + relu(−b − μ_k)²)                 b = soft bound (1.1)
//   total    = policy + ½ c_v value − c_e entropy + c_b bounds
//   kl       = mean(Σ_k log(σ_old/σ) + (σ² + (μ − μ_old)²) / (2 σ_old²) − ½)   KL(new ‖ old), rl_games' form
// Values and returns are in the (normalised) units the critic predicts.
#pragma once

#include <torch/types.h>

namespace recoil::learning {

struct PpoCoefficients {
  double clip_ratio = 0.2;
  bool clip_value_loss = true;
  double critic_coefficient = 2.0;
  double entropy_coefficient = 1e-4;
  double bounds_loss_coefficient = 1e-4;
  double action_soft_bound = 1.1;
};

// What the rollout recorded for a minibatch.
struct PpoSamples {
  torch::Tensor action;            // [B, A] unclipped
  torch::Tensor old_neg_log_prob;  // [B]
  torch::Tensor advantage;         // [B]
  torch::Tensor old_value;         // [B] critic units
  torch::Tensor value_target;      // [B] critic units
  torch::Tensor old_mean;          // [B, A]
  torch::Tensor old_log_std;       // [A]
};

struct PpoLoss {
  torch::Tensor total;                            // differentiable
  torch::Tensor critic_total;                     // differentiable: 0.5 c_v · value loss alone (critic warm-up)
  torch::Tensor policy, value, entropy, bounds;   // detached scalars
  torch::Tensor kl;                               // detached scalar
};

// −log N(action; mean, exp(log_std)²), summed over the action dimensions: [B].
torch::Tensor gaussian_neg_log_prob(const torch::Tensor& action, const torch::Tensor& mean,
                                    const torch::Tensor& log_std);
// Entropy of the diagonal Gaussian, summed over action dimensions (a scalar).
torch::Tensor gaussian_entropy(const torch::Tensor& log_std);
// Mean over the batch of KL(new ‖ old), see above.
torch::Tensor gaussian_kl(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& old_mean,
                          const torch::Tensor& old_log_std);

PpoLoss ppo_loss(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& value,
                 const PpoSamples& samples, const PpoCoefficients& coefficients);

}  // namespace recoil::learning
