// VecEnv::noise_free_frame: what the observation's newest frame would read
// without sensor noise (the true state a training teacher reads). Two
// environments that differ only in their sensor noise, flown with the same
// fixed actions, follow the same states: the noisy one's noise-free frame must
// be the quiet one's observation, float for float.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

std::string noisy_scenario() {
  return "[scenario]\nenvs = 5\nthreads = 2\nseed = 3\n"
         "[timing]\nepisode_steps = 40\n"
         "[observation]\nposition_noise_m = 0.01\nvelocity_noise_m_s = 0.03\nattitude_noise = 0.005\n"
         "body_rate_noise_rad_s = 0.03\n"
         "[initial]\nposition_m = [0.3, 0.3, 0.3]\nattitude_rad = [0.1, 0.1, 0.1]\n"
         "[shot]\nfire_time_min_s = 0.02\nfire_time_max_s = 0.1\nlead_time_s = 0.1\njitter_s = 0.02\n"
         "[disturbance]\nplugin = \"recoil_impulse\"\n"
         "[disturbance.config]\npeak_force_min_n = -300.0\npeak_force_max_n = -200.0\n"
         "[trigger]\nplugin = \"pulse\"\n"
         "[controller]\nplugin = \"rate_pid\"\n"
         "[policy]\nplugin = \"position_hold\"\n";
}

TEST(NoiseFreeFrame, IsTheObservationOfTheSameStateWithoutNoise) {
  auto registry = recoil::test::registry();
  const recoil::Scenario noisy = recoil::parse_scenario(noisy_scenario(), "noisy.toml");
  const recoil::Scenario quiet = recoil::parse_scenario(
      noisy_scenario(), "quiet.toml",
      {"observation.position_noise_m=0", "observation.velocity_noise_m_s=0", "observation.attitude_noise=0",
       "observation.body_rate_noise_rad_s=0"});
  recoil::VecEnv a(noisy, registry, /*load_policy=*/false), b(quiet, registry, /*load_policy=*/false);
  a.reset_all();
  b.reset_all();
  const uint32_t n = noisy.num_envs, size = noisy.observation_size();
  ASSERT_EQ(size, RECOIL_OBS_FRAME_SIZE);
  std::vector<float> frame(RECOIL_OBS_FRAME_SIZE);
  uint32_t noisy_differs = 0;
  for (uint32_t step = 0; step < 60; ++step) {  // past a shot and an episode end
    for (uint32_t e = 0; e < n; ++e) {
      a.noise_free_frame(e, frame.data());
      const float* expected = &b.buffers().observation[static_cast<size_t>(e) * size];
      EXPECT_EQ(std::memcmp(frame.data(), expected, sizeof(float) * RECOIL_OBS_FRAME_SIZE), 0)
          << "env " << e << " step " << step;
      noisy_differs += std::memcmp(&a.buffers().observation[static_cast<size_t>(e) * size], expected,
                                   sizeof(float) * RECOIL_OBS_FRAME_SIZE) != 0;
    }
    for (recoil::VecEnv* env : {&a, &b})
      for (uint32_t e = 0; e < n; ++e) {
        float* action = &env->buffers().action[RECOIL_ACTION_SIZE * e];
        action[0] = 0.02f * static_cast<float>(e);
        action[1] = 0.05f;
        action[2] = -0.03f;
      }
    a.step();
    b.step();
  }
  EXPECT_EQ(noisy_differs, 60u * n) << "the noisy observations should differ from the quiet ones";
}

}  // namespace
