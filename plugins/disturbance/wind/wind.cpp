// disturbance "wind": aerodynamic drag of the airframe in a moving air mass,
// a mean wind per episode plus Ornstein–Uhlenbeck gusts. Force at the centre
// of mass, in the body frame; torque zero (the drag acts at the centre of mass).
//
// Law (world frame W, z up):
//   air velocity     w(t) = w_mean + g(t)
//   mean wind        w_mean = U (cos a, sin a, 0) + (0, 0, vertical_m_s), drawn in reset():
//                    U ~ U[speed_min_m_s, speed_max_m_s], a ~ U[direction_min_deg,
//                    direction_max_deg]: the azimuth the air moves TO, from world +x
//                    towards +y (a = 0: the air moves along +x, pushing the airframe +x)
//   drag             F_W = -k |v_rel| v_rel,  v_rel = v - w(t)  (v: the airframe's
//                    velocity, world), k = drag_coefficient_n_s2_m2, the same on every axis
//   output           F_B = R^T F_W  (R: the batch attitude, body to world)
//
// Gust model: each world axis has its own Ornstein–Uhlenbeck velocity with
// standard deviation sigma = gust_std_m_s and correlation time tau =
// gust_time_constant_s, E[g(t) g(t+s)] = sigma^2 exp(-|s| / tau). step() advances
// it by the exact transition of the process over the call's dt_s:
//     g <- g exp(-dt/tau) + sigma sqrt(1 - exp(-2 dt/tau)) N(0, 1)
// so the statistics do not depend on the step size. reset() draws g from the
// stationary distribution N(0, sigma^2) per axis: a gust is already blowing at
// t = 0. N(0, 1) comes from the environment's stream by Box–Muller
// (recoil_rng_uniform); with sigma = 0 no numbers are drawn after reset().
// Default tau = 2 s: between the Dryden low-altitude scales L/V at 6 m height
// and 5 m/s wind (vertical L_w = h = 6.1 m -> 1.2 s; along-wind L_u =
// h / (0.177 + 0.000823 h)^1.2 with h in ft = 144 ft = 44 m -> 8.8 s).
//
// Drag coefficient k = 1/2 rho C_d A, default 0.06125 N s^2/m^2 = 1/2 * 1.225 kg/m^3
// (sea-level air) * C_d 1.0 (a bluff body: frame, arms, motors, cannon) * A 0.1 m^2
// (an assumed projected area of a 3.1 kg quadrotor of 0.28 m arms). These are
// assumptions, not measurements; the drag is taken isotropic (one k for every
// direction of v_rel), which a real airframe is not. Terminal velocity of the
// unpowered airframe: sqrt(m g / k) = sqrt(3.1 * 9.81 / 0.06125) = 22.3 m/s.
//
// The force of a call is the drag at the start of its interval [time_s, time_s +
// dt_s) (velocity and gust held over the step), not an average over it.
// Defaults: speed 0 .. 0 and gust_std 0, still air: the plugin is pure drag.
// It delivers no shot: its privileged facts are 0.
//
// State (host-owned, per environment): [w_mean_m_s[3], gust_m_s[3]], world frame.
// step() writes the gust row of the environments it is given (and draws from
// their streams), never the instance: disjoint ranges may run concurrently.
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "recoil/checked_config.hpp"
#include "recoil/sdk.hpp"

namespace {

constexpr uint32_t kStateDoubles = 6;  // mean wind [3], gust [3]

const recoil_config_key kKeys[] = {
    {"speed_min_m_s", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 50.0,
     "lower bound of the per-episode mean horizontal wind speed (m/s)"},
    {"speed_max_m_s", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 50.0,
     "upper bound of the per-episode mean horizontal wind speed (m/s)"},
    {"direction_min_deg", RECOIL_VALUE_NUMBER, 0.0, "", -360.0, 360.0,
     "lower bound of the wind azimuth, the direction the air moves to, from world +x towards +y (deg)"},
    {"direction_max_deg", RECOIL_VALUE_NUMBER, 360.0, "", -360.0, 360.0,
     "upper bound of the wind azimuth (deg)"},
    {"vertical_m_s", RECOIL_VALUE_NUMBER, 0.0, "", -10.0, 10.0, "mean vertical wind, world z, up positive (m/s)"},
    {"gust_std_m_s", RECOIL_VALUE_NUMBER, 0.0, "", 0.0, 20.0,
     "standard deviation of the Ornstein-Uhlenbeck gust, per world axis (m/s)"},
    {"gust_time_constant_s", RECOIL_VALUE_NUMBER, 2.0, "", 1.0e-3, 1.0e3,
     "correlation time of the gust: autocorrelation exp(-lag / this) (s)"},
    {"drag_coefficient_n_s2_m2", RECOIL_VALUE_NUMBER, 0.06125, "", 0.0, 100.0,
     "k in F = -k |v_rel| v_rel: 1/2 rho C_d A, default 1/2 * 1.225 * 1.0 * 0.1 m^2 (N s^2/m^2)"},
};

double checked(const recoil::sdk::Config& config, const char* key) {
  return recoil::plugins::checked_number(config, kKeys, key);
}

void require_ordered(double min_value, double max_value, const char* min_key, const char* max_key) {
  if (min_value > max_value)
    throw std::invalid_argument(std::string("config key '") + max_key + "' = " +
                                recoil::plugins::number_text(max_value) + " must be >= '" + min_key + "' = " +
                                recoil::plugins::number_text(min_value));
}

// Three independent N(0, 1) draws: two Box–Muller pairs, the fourth value unused
// (keeping it would need a cache, and the instance must not change in step()).
void standard_normals(uint64_t* rng, double out[3]) {
  double pair[4];
  for (int k = 0; k < 4; k += 2) {
    const double u1 = 1.0 - recoil_rng_uniform(rng);  // (0, 1]: the log stays finite
    const double u2 = recoil_rng_uniform(rng);
    const double radius = std::sqrt(-2.0 * std::log(u1));
    pair[k] = radius * std::cos(2.0 * std::numbers::pi * u2);
    pair[k + 1] = radius * std::sin(2.0 * std::numbers::pi * u2);
  }
  out[0] = pair[0];
  out[1] = pair[1];
  out[2] = pair[2];
}

class Wind {
 public:
  Wind(const recoil::sdk::Config& config, const recoil_setup&)
      : speed_min_m_s_(checked(config, "speed_min_m_s")),
        speed_max_m_s_(checked(config, "speed_max_m_s")),
        direction_min_deg_(checked(config, "direction_min_deg")),
        direction_max_deg_(checked(config, "direction_max_deg")),
        vertical_m_s_(checked(config, "vertical_m_s")),
        gust_std_m_s_(checked(config, "gust_std_m_s")),
        gust_time_constant_s_(checked(config, "gust_time_constant_s")),
        drag_n_s2_m2_(checked(config, "drag_coefficient_n_s2_m2")) {
    require_ordered(speed_min_m_s_, speed_max_m_s_, "speed_min_m_s", "speed_max_m_s");
    require_ordered(direction_min_deg_, direction_max_deg_, "direction_min_deg", "direction_max_deg");
  }

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t row = env_index[i];
      uint64_t* rng = batch.rng + row;
      double* mean_m_s = batch.state + static_cast<size_t>(row) * kStateDoubles;
      double* gust_m_s = mean_m_s + 3;
      const double speed_m_s = recoil_rng_range(rng, speed_min_m_s_, speed_max_m_s_);
      const double azimuth_rad =
          recoil_rng_range(rng, direction_min_deg_, direction_max_deg_) * (std::numbers::pi / 180.0);
      mean_m_s[0] = speed_m_s * std::cos(azimuth_rad);
      mean_m_s[1] = speed_m_s * std::sin(azimuth_rad);
      mean_m_s[2] = vertical_m_s_;
      gust_m_s[0] = gust_m_s[1] = gust_m_s[2] = 0.0;
      if (gust_std_m_s_ > 0.0) {
        double normal[3];
        standard_normals(rng, normal);
        for (int k = 0; k < 3; ++k) gust_m_s[k] = gust_std_m_s_ * normal[k];
      }
      // No shot: the facts of this disturbance are 0.
      if (batch.shot_impulse_body_n_s)
        for (int k = 0; k < 3; ++k) batch.shot_impulse_body_n_s[3 * static_cast<size_t>(row) + k] = 0.0;
      if (batch.shot_duration_s) batch.shot_duration_s[row] = 0.0;
    }
  }

  void step(const recoil_batch& batch) const {
    if (!(batch.dt_s > 0.0)) throw std::invalid_argument("batch.dt_s must be > 0");
    if (!batch.velocity_m_s || !batch.attitude_wxyz)
      throw std::invalid_argument("the wind needs the batch's velocity_m_s and attitude_wxyz");
    // The exact OU transition over dt_s; 1 - e^(-2x) by expm1 for small steps.
    const double decay = std::exp(-batch.dt_s / gust_time_constant_s_);
    const double kick_m_s = gust_std_m_s_ * std::sqrt(-std::expm1(-2.0 * batch.dt_s / gust_time_constant_s_));
    for (uint32_t row = 0; row < batch.count; ++row) {
      double* mean_m_s = batch.state + static_cast<size_t>(row) * kStateDoubles;
      double* gust_m_s = mean_m_s + 3;
      const double* v = batch.velocity_m_s + 3 * static_cast<size_t>(row);
      double relative_m_s[3];
      for (int k = 0; k < 3; ++k) relative_m_s[k] = v[k] - (mean_m_s[k] + gust_m_s[k]);
      const double speed_m_s = std::sqrt(relative_m_s[0] * relative_m_s[0] + relative_m_s[1] * relative_m_s[1] +
                                         relative_m_s[2] * relative_m_s[2]);
      double force_world_n[3];
      for (int k = 0; k < 3; ++k) force_world_n[k] = -drag_n_s2_m2_ * speed_m_s * relative_m_s[k];
      // F_B = R^T F_W, R from the unit quaternion (w, x, y, z), body to world.
      const double* q = batch.attitude_wxyz + 4 * static_cast<size_t>(row);
      const double w = q[0], x = q[1], y = q[2], z = q[3];
      const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                              {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                              {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
      double* force = batch.force_body_n + 3 * static_cast<size_t>(row);
      double* torque = batch.torque_body_nm + 3 * static_cast<size_t>(row);
      for (int i = 0; i < 3; ++i)
        force[i] = r[0][i] * force_world_n[0] + r[1][i] * force_world_n[1] + r[2][i] * force_world_n[2];
      torque[0] = torque[1] = torque[2] = 0.0;
      if (gust_std_m_s_ > 0.0) {
        double normal[3];
        standard_normals(batch.rng + row, normal);
        for (int k = 0; k < 3; ++k) gust_m_s[k] = gust_m_s[k] * decay + kick_m_s * normal[k];
      }
    }
  }

 private:
  double speed_min_m_s_;
  double speed_max_m_s_;
  double direction_min_deg_;
  double direction_max_deg_;
  double vertical_m_s_;
  double gust_std_m_s_;
  double gust_time_constant_s_;
  double drag_n_s2_m2_;
};

}  // namespace

RECOIL_PLUGIN(Wind, RECOIL_KIND_DISTURBANCE, "wind", "1.0.0",
              "drag in a mean wind per episode with Ornstein-Uhlenbeck gusts (stack it with recoil_impulse)", kKeys,
              kStateDoubles)
