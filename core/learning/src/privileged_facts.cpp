#include "recoil/learning/privileged_facts.hpp"

#include <algorithm>
#include <cmath>

namespace recoil::learning {

void write_privileged_facts(const EnvBuffers& b, const AirframeParams& nominal, uint32_t env, float* out) {
  const double t = b.time_s[env], shot = b.shot_time_s[env];
  const bool has_shot = std::isfinite(shot);
  const double* impulse = &b.shot_impulse_body_n_s[3 * env];
  const double* force = &b.step_force_body_n[3 * env];
  out[0] = static_cast<float>(has_shot ? std::clamp(shot - t, 0.0, 1.0) : 1.0);
  out[1] = static_cast<float>(has_shot ? std::clamp(t - shot, 0.0, 1.0) : 0.0);
  out[2] = has_shot ? 1.0f : 0.0f;
  out[3] = std::isfinite(b.fire_time_s[env]) ? 1.0f : 0.0f;
  // A disturbance may draw a shot the false alarm never fires: no shot, no impulse.
  const double impulse_n_s = std::sqrt(impulse[0] * impulse[0] + impulse[1] * impulse[1] + impulse[2] * impulse[2]);
  out[4] = static_cast<float>(has_shot ? impulse_n_s / 10.0 : 0.0);
  out[5] = static_cast<float>(has_shot ? b.shot_duration_s[env] / 0.01 : 0.0);
  out[6] = static_cast<float>((b.mass_kg[env] / nominal.mass_kg - 1.0) * 10.0);
  out[7] = static_cast<float>((b.inertia_kg_m2[3 * env] / nominal.inertia_kg_m2[0] - 1.0) * 10.0);
  out[8] = static_cast<float>((b.thrust_coefficient[env] / nominal.thrust_coefficient - 1.0) * 10.0);
  out[9] = static_cast<float>(b.action_latency_steps[env]);
  out[10] = static_cast<float>(b.rotor_lag_keep[env]);
  for (int k = 0; k < 3; ++k) out[11 + k] = static_cast<float>(std::clamp(force[k] / 100.0, -10.0, 10.0));
}

}  // namespace recoil::learning
