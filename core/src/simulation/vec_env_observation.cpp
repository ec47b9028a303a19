// The observation: each environment's frame (with sensor noise if the
// scenario asks for it) and its history, and the noise-free frame of a teacher.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "recoil/core/rotation.hpp"
#include "recoil/core/vec_env.hpp"
#include "vec_env_internal.hpp"

namespace recoil {

namespace {

double gaussian(uint64_t* rng) {
  // Box–Muller; 1 − u keeps the logarithm finite.
  const double u1 = 1.0 - recoil_rng_uniform(rng);
  const double u2 = recoil_rng_uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

void VecEnv::write_observation(uint32_t env, bool fill_history) {
  EnvBuffers& b = buffers_;
  float* obs = &b.observation[static_cast<size_t>(observation_size_) * env];
  constexpr uint32_t frame = RECOIL_OBS_FRAME_SIZE;
  // Age the history by a frame, unless the frame now current is not one to
  // keep (history_every_steps > 1: only every that many steps' frame is).
  const uint32_t every = scenario_.observation.history_every_steps;
  const bool keep_current = every <= 1 || (b.step_in_episode[env] - 1) % every == 0;
  if (!fill_history && observation_size_ > frame && keep_current)
    std::memmove(obs + frame, obs, sizeof(float) * (observation_size_ - frame));
  const ObservationParams& noise = scenario_.observation;
  uint64_t* rng = &noise_rng_[env];
  // n values into out, each with Gaussian noise of sigma when sigma > 0 (the
  // test once per group: without noise the values are only narrowed to float).
  auto put = [&](float* out, const double* values, int n, double sigma) {
    if (sigma > 0)
      for (int k = 0; k < n; ++k) out[k] = static_cast<float>(values[k] + sigma * gaussian(rng));
    else
      for (int k = 0; k < n; ++k) out[k] = static_cast<float>(values[k]);
  };
  put(obs, &b.position_m[3 * env], 3, noise.position_noise_m);
  put(obs + 3, &b.velocity_m_s[3 * env], 3, noise.velocity_noise_m_s);
  double rotation[9];  // row-major R, body to world
  rotation_matrix_row_major(&b.attitude_wxyz[4 * env], rotation);
  put(obs + 6, rotation, 9, noise.attitude_noise);
  put(obs + 15, &b.body_rate_rad_s[3 * env], 3, noise.body_rate_noise_rad_s);
  obs[18] = static_cast<float>(b.trigger[env]);
  if (fill_history)
    for (uint32_t f = frame; f < observation_size_; f += frame) std::memcpy(obs + f, obs, sizeof(float) * frame);
}

// Every environment's observation after a step (a new episode's fills its
// history; a running one's ages it by a frame). Without noise or history,
// the frame is written straight from the buffers: the same narrowing to
// float as write_observation(), without its per-environment call and tests.
void VecEnv::write_observations(uint32_t first, uint32_t count) {
  EnvBuffers& b = buffers_;
  const ObservationParams& noise = scenario_.observation;
  const bool noise_free = !(noise.position_noise_m > 0) && !(noise.velocity_noise_m_s > 0) &&
                          !(noise.attitude_noise > 0) && !(noise.body_rate_noise_rad_s > 0);
  if (!noise_free || observation_size_ != RECOIL_OBS_FRAME_SIZE) {
    for (uint32_t e = first; e < first + count; ++e) write_observation(e, b.ended[e] != EpisodeEnd::running);
    return;
  }
  float* const observation = b.observation.data();
  const double* const position = b.position_m.data();
  const double* const velocity = b.velocity_m_s.data();
  const double* const attitude = b.attitude_wxyz.data();
  const double* const body_rate = b.body_rate_rad_s.data();
  const double* const trigger = b.trigger.data();
  for (uint32_t e = first; e < first + count; ++e) {
    float* obs = observation + static_cast<size_t>(RECOIL_OBS_FRAME_SIZE) * e;
    for (int k = 0; k < 3; ++k) obs[k] = static_cast<float>(position[3 * e + k]);
    for (int k = 0; k < 3; ++k) obs[3 + k] = static_cast<float>(velocity[3 * e + k]);
    rotation_matrix_row_major(attitude + 4 * e, obs + 6);
    for (int k = 0; k < 3; ++k) obs[15 + k] = static_cast<float>(body_rate[3 * e + k]);
    obs[18] = static_cast<float>(trigger[e]);
  }
}

void VecEnv::noise_free_frame(uint32_t env, float* out) const {
  const EnvBuffers& b = buffers_;
  std::copy_n(&b.position_m[3 * env], 3, out);  // narrowed to float, as write_observation does
  std::copy_n(&b.velocity_m_s[3 * env], 3, out + 3);
  rotation_matrix_row_major(&b.attitude_wxyz[4 * env], out + 6);
  std::copy_n(&b.body_rate_rad_s[3 * env], 3, out + 15);
  out[18] = static_cast<float>(b.trigger[env]);
}

}  // namespace recoil
