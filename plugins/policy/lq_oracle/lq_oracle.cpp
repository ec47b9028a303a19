// policy "lq_oracle": the bound. Told the true shot time, impulse and duration
// (the privileged episode facts: RECOIL_FLAG_PRIVILEGED), it flies optimal
// preview control on the linearised hover model with the known disturbance,
// re-solved from the measured state at every policy step (receding horizon),
// through the same action interface as every policy (collective thrust and
// body-rate references). Not a deployable controller: no real airframe knows
// when and how hard its next shot lands to the millisecond and newton.
//
// Linear model per horizontal axis (x, and y alike), policy step dt:
//   ṗ = v,  v̇ = g θ + d(t),  θ̇ = ω,  ω̇ = (u − ω) / τ_r
// θ: the tilt of the thrust axis towards +x (R₀₂, for y R₁₂), ω its rate
// (from the body rates, R (ω × ẑ)), u the commanded tilt rate, τ_r =
// rate_time_constant_s (the rate controller's lag), d the shot's acceleration
// (the known impulse rotated to world with the current attitude, spread over
// its duration). Vertical: ṗ_z = v_z, v̇_z = a_z + d_z, and the collective is
// f_a = m (g + a_z) / R₂₂ − m g so that the thrust's vertical part is what the
// model asks for whatever the tilt. Discretised exactly (zero-order hold).
//
// Cost (per step, every axis): w_p p² + w_v v² + w_θ θ² + r u²
// (position_weight_per_m2, velocity_weight_s2_per_m2, tilt_weight_per_rad2,
// rate_input_weight_s2_per_rad2; vertical: the same w_p, w_v and
// vertical_input_weight_s4_per_m2 on a_z), plus aim_weight_per_rad2 · θ_x² at
// the state just before the shot lands (the aim constraint: the cannon along
// body x points level when pitch is 0). The optimal law is
//   u_k = −K_k x_k − (r + BᵀP_{k+1}B)⁻¹ Bᵀ (P_{k+1} w_k + q_{k+1}),
//   q_k = (A − B K_k)ᵀ (P_{k+1} w_k + q_{k+1})
// (preview_lq.hpp), w_k the shot's effect on the state in step k, the gains
// stationary except over the steps before the aim step. The commanded tilt
// rates (u_x, u_y) become body-rate references by inverting ż_B = R (ω × ẑ).
// Without a shot ahead (or facts not given) it is the stationary LQ regulator.
//
// State: none (it reads the facts each step). Keys: the weights above,
// rate_time_constant_s, preview_s (how far ahead the feed-forward looks).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "preview_lq.hpp"
#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"

namespace {

namespace lq = recoil::plugins::lq;

const recoil_config_key kKeys[] = {
    {"position_weight_per_m2", RECOIL_VALUE_NUMBER, 1.0, "", 1e-6, 1e6, "w_p: weight of the position error² per step (1/m²)"},
    {"velocity_weight_s2_per_m2", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 1e6, "w_v: weight of the velocity² per step (s²/m²)"},
    {"tilt_weight_per_rad2", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 1e6, "w_θ: weight of the tilt² per step (1/rad²)"},
    {"rate_input_weight_s2_per_rad2", RECOIL_VALUE_NUMBER, 0.01, "", 1e-9, 1e6,
     "r: weight of the commanded tilt rate² per step (s²/rad²)"},
    {"vertical_input_weight_s4_per_m2", RECOIL_VALUE_NUMBER, 0.001, "", 1e-9, 1e6,
     "weight of the commanded vertical acceleration² per step (s⁴/m²)"},
    {"aim_weight_per_rad2", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 1e9,
     "weight of pitch² at the state just before the shot (0: aim-free) (1/rad²)"},
    {"rate_time_constant_s", RECOIL_VALUE_NUMBER, 0.04, "", 1e-3, 1.0, "τ_r: the rate loop's lag in the model (s)"},
    {"preview_s", RECOIL_VALUE_NUMBER, 3.0, "", 0.0, 60.0, "how far ahead the shot is taken into account (s)"},
};

constexpr std::size_t kHorizontalStates = 4;  // p, v, θ, ω
constexpr std::size_t kVerticalStates = 2;    // p_z, v_z
constexpr uint32_t kPositionOffset = 0, kVelocityOffset = 3, kAttitudeOffset = 6, kBodyRateOffset = 15;

class LqOracle {
 public:
  static constexpr uint32_t kFlags = RECOIL_FLAG_PARALLEL_POLICY | RECOIL_FLAG_PRIVILEGED;

  LqOracle(const recoil::sdk::Config& config, const recoil_setup& setup)
      : mass_kg_(recoil::plugins::positive_setup_value(setup.mass_kg, "mass_kg")),
        gravity_m_s2_(recoil::plugins::positive_setup_value(setup.gravity_m_s2, "gravity_m_s2")),
        dt_s_(recoil::plugins::positive_setup_value(setup.policy_dt_s, "policy_dt_s")),
        max_collective_thrust_n_(
            recoil::plugins::positive_setup_value(setup.max_collective_thrust_n, "max_collective_thrust_n")),
        max_body_rate_rad_s_(recoil::plugins::positive_setup_value(setup.max_body_rate_rad_s, "max_body_rate_rad_s")),
        preview_steps_(static_cast<long>(std::ceil(checked("preview_s", config) / dt_s_))) {
    if (setup.observation_size < RECOIL_OBS_FRAME_SIZE)
      throw std::invalid_argument("setup.observation_size must hold at least one 19-value frame");
    if (setup.action_size != RECOIL_ACTION_SIZE) throw std::invalid_argument("setup.action_size must be 3");
    const double w_p = checked("position_weight_per_m2", config);
    const double w_v = checked("velocity_weight_s2_per_m2", config);
    const double w_tilt = checked("tilt_weight_per_rad2", config);
    const double tau_s = checked("rate_time_constant_s", config);
    const double aim = checked("aim_weight_per_rad2", config);

    lq::Mat<kHorizontalStates> a_c{};
    a_c[0 * 4 + 1] = 1.0;
    a_c[1 * 4 + 2] = gravity_m_s2_;
    a_c[2 * 4 + 3] = 1.0;
    a_c[3 * 4 + 3] = -1.0 / tau_s;
    const lq::Vec<kHorizontalStates> b_c = {0, 0, 0, 1.0 / tau_s};
    lq::Mat<kHorizontalStates> a_d;
    lq::Vec<kHorizontalStates> b_d;
    lq::discretise<kHorizontalStates>(a_c, b_c, dt_s_, a_d, b_d);
    const lq::Vec<kHorizontalStates> q = {w_p, w_v, w_tilt, 0.0};
    const double r = checked("rate_input_weight_s2_per_rad2", config);
    try {
      pitch_axis_ = std::make_unique<lq::PreviewLq<kHorizontalStates>>(a_d, b_d, q, r, 2, aim,
                                                                       static_cast<std::size_t>(preview_steps_) + 1);
      roll_axis_ = std::make_unique<lq::PreviewLq<kHorizontalStates>>(a_d, b_d, q, r, 2, 0.0, 0);
      const lq::Mat<kVerticalStates> a_z = {1.0, dt_s_, 0.0, 1.0};
      const lq::Vec<kVerticalStates> b_z = {0.5 * dt_s_ * dt_s_, dt_s_};
      vertical_ = std::make_unique<lq::PreviewLq<kVerticalStates>>(
          a_z, b_z, lq::Vec<kVerticalStates>{w_p, w_v}, checked("vertical_input_weight_s4_per_m2", config), 0, 0.0, 0);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("position_weight_per_m2 and the input weights: ") + e.what());
    }
  }

  void reset(const recoil_batch&, const uint32_t*, uint32_t) const {}

  void step(const recoil_batch& batch) const {
    std::vector<lq::Vec<kHorizontalStates>> w_x, w_y;
    std::vector<lq::Vec<kVerticalStates>> w_z;
    for (uint32_t row = 0; row < batch.count; ++row) {
      const float* frame = batch.observation + static_cast<size_t>(row) * batch.observation_size;
      std::array<double, 9> rm;
      for (int i = 0; i < 9; ++i) rm[i] = frame[kAttitudeOffset + i];
      const double wx = frame[kBodyRateOffset], wy = frame[kBodyRateOffset + 1];
      // ż_B = R (ω × ẑ) = R (ω_y, −ω_x, 0): the tilt rates, world x and y.
      const double tilt_rate_x = rm[0] * wy - rm[1] * wx;
      const double tilt_rate_y = rm[3] * wy - rm[4] * wx;
      const lq::Vec<kHorizontalStates> sx = {frame[kPositionOffset], frame[kVelocityOffset], rm[2], tilt_rate_x};
      const lq::Vec<kHorizontalStates> sy = {frame[kPositionOffset + 1], frame[kVelocityOffset + 1], rm[5], tilt_rate_y};
      const lq::Vec<kVerticalStates> sz = {frame[kPositionOffset + 2], frame[kVelocityOffset + 2]};

      long aim_step = -1;
      w_x.clear();
      w_y.clear();
      w_z.clear();
      shot_preview(batch, row, rm, aim_step, w_x, w_y, w_z);

      const double u_x = pitch_axis_->action(sx, w_x, aim_step);
      const double u_y = roll_axis_->action(sy, w_y, -1);
      const double a_z = vertical_->action(sz, w_z, -1);

      // Body-rate references: solve [R00 −R01; R10 −R11] (ω_y, ω_x) = (u_x, u_y).
      const double det = -rm[0] * rm[4] + rm[1] * rm[3];
      double ref_x = 0, ref_y = 0;
      if (std::abs(det) > 1e-6) {
        ref_y = (-rm[4] * u_x + rm[1] * u_y) / det;
        ref_x = (rm[0] * u_y - rm[3] * u_x) / det;
      }
      const double cos_tilt = std::max(rm[8], 0.3);  // past ~73° of tilt the compensation would run away
      const double collective_n = mass_kg_ * (gravity_m_s2_ + a_z) / cos_tilt - mass_kg_ * gravity_m_s2_;

      float* action = batch.action + static_cast<size_t>(row) * RECOIL_ACTION_SIZE;
      action[0] = static_cast<float>(recoil::sdk::clamp(collective_n / max_collective_thrust_n_, -1.0, 1.0));
      action[1] = static_cast<float>(recoil::sdk::clamp(ref_x / max_body_rate_rad_s_, -1.0, 1.0));
      action[2] = static_cast<float>(recoil::sdk::clamp(ref_y / max_body_rate_rad_s_, -1.0, 1.0));
    }
  }

 private:
  // The shot's effect on the model's state over the coming steps, from the
  // privileged facts; aim_step: steps from now to the state just before it.
  void shot_preview(const recoil_batch& batch, uint32_t row, const std::array<double, 9>& rm, long& aim_step,
                    std::vector<lq::Vec<kHorizontalStates>>& w_x, std::vector<lq::Vec<kHorizontalStates>>& w_y,
                    std::vector<lq::Vec<kVerticalStates>>& w_z) const {
    if (!batch.shot_time_s || !batch.shot_impulse_body_n_s || !batch.shot_duration_s || !batch.time_s) return;
    const double now_s = batch.time_s[row];
    const double shot_s = batch.shot_time_s[row];
    const double duration_s = batch.shot_duration_s[row];
    const double* impulse_body = batch.shot_impulse_body_n_s + 3 * static_cast<size_t>(row);
    if (!std::isfinite(shot_s) || !(duration_s > 0.0)) return;
    const double shot_end_s = shot_s + duration_s;
    if (shot_end_s <= now_s) return;  // behind us
    const long first = static_cast<long>(std::floor((shot_s - now_s) / dt_s_ + 1e-9));
    aim_step = first >= 0 ? first : -1;
    const long last = static_cast<long>(std::ceil((shot_end_s - now_s) / dt_s_ - 1e-9)) - 1;
    if (first > preview_steps_) {
      aim_step = -1;  // too far ahead: neither the shot nor its aim step is planned for yet
      return;
    }
    // Impulse in the world frame with the current attitude, as a mean acceleration over the shot.
    double accel[3];
    for (int i = 0; i < 3; ++i)
      accel[i] = (rm[3 * i] * impulse_body[0] + rm[3 * i + 1] * impulse_body[1] + rm[3 * i + 2] * impulse_body[2]) /
                 (mass_kg_ * duration_s);
    const std::size_t steps = static_cast<std::size_t>(last + 1);
    w_x.assign(steps, {});
    w_y.assign(steps, {});
    w_z.assign(steps, {});
    for (long j = std::max(0L, first); j <= last; ++j) {
      const double begin_s = now_s + j * dt_s_, end_s = begin_s + dt_s_;
      const double o0 = std::max(begin_s, shot_s), o1 = std::min(end_s, shot_end_s);
      if (!(o1 > o0)) continue;
      const double overlap_s = o1 - o0, lever_s = end_s - 0.5 * (o0 + o1);
      const std::size_t k = static_cast<std::size_t>(j);
      w_x[k] = {accel[0] * overlap_s * lever_s, accel[0] * overlap_s, 0, 0};
      w_y[k] = {accel[1] * overlap_s * lever_s, accel[1] * overlap_s, 0, 0};
      w_z[k] = {accel[2] * overlap_s * lever_s, accel[2] * overlap_s};
    }
  }

  static double checked(const char* key, const recoil::sdk::Config& config) {
    return recoil::plugins::checked_number(config, kKeys, key);
  }

  double mass_kg_, gravity_m_s2_, dt_s_, max_collective_thrust_n_, max_body_rate_rad_s_;
  long preview_steps_;
  std::unique_ptr<lq::PreviewLq<kHorizontalStates>> pitch_axis_, roll_axis_;
  std::unique_ptr<lq::PreviewLq<kVerticalStates>> vertical_;
};

}  // namespace

RECOIL_PLUGIN(LqOracle, RECOIL_KIND_POLICY, "lq_oracle", "1.0.0",
              "the bound: preview LQ on the linearised hover model, told the true shot time and force (privileged)",
              kKeys, 0)
