#include "recoil/px4/ulog_flight_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "recoil/core/airframe_params.hpp"

namespace recoil::px4 {

namespace {

// The records, laid out as their formats below (PX4's uORB structs, packed).
#pragma pack(push, 1)
struct VehicleLocalPosition {
  uint64_t timestamp, ref_timestamp;
  double ref_lat, ref_lon;
  float x, y, z, delta_xy[2], delta_z, vx, vy, vz, z_deriv, delta_vxy[2], delta_vz, ax, ay, az, heading,
      delta_heading, ref_alt, dist_bottom, eph, epv, evh, evv, vxy_max, vz_max, hagl_min, hagl_max;
  uint8_t xy_valid, z_valid, v_xy_valid, v_z_valid, xy_reset_counter, z_reset_counter, vxy_reset_counter,
      vz_reset_counter, heading_reset_counter, xy_global, z_global, dist_bottom_valid, padding[4];
};
struct VehicleAttitude {
  uint64_t timestamp;
  float q[4], delta_q_reset[4];
  uint8_t quat_reset_counter, padding[7];
};
struct VehicleAngularVelocity {
  uint64_t timestamp, timestamp_sample;
  float xyz[3];
  uint8_t padding[4];
};
struct VehicleRatesSetpoint {
  uint64_t timestamp;
  float roll, pitch, yaw, thrust_body[3];
};
struct ActuatorMotors {
  uint64_t timestamp, timestamp_sample;
  float control[12];
  uint16_t reversible_flags;
  uint8_t padding[6];
};
struct SensorCombined {
  uint64_t timestamp;
  float gyro_rad[3];
  uint32_t gyro_integral_dt;
  int32_t accelerometer_timestamp_relative;
  float accelerometer_m_s2[3];
  uint32_t accelerometer_integral_dt;
  uint8_t accelerometer_clipping, padding[3];
};
struct RecoilShot {
  uint64_t timestamp;
  float force_n[3], impulse_n_s[3], trigger;
  uint8_t active, padding[3];
};
#pragma pack(pop)
static_assert(sizeof(VehicleLocalPosition) == 160 && sizeof(VehicleAttitude) == 48 &&
              sizeof(VehicleAngularVelocity) == 32 && sizeof(VehicleRatesSetpoint) == 32 &&
              sizeof(ActuatorMotors) == 72 && sizeof(SensorCombined) == 48 && sizeof(RecoilShot) == 40);

// PX4 leaves a format's trailing padding out of the logged message.
template <class T>
constexpr size_t logged_size(size_t trailing_padding) { return sizeof(T) - trailing_padding; }

// recoil's frames to PX4's: a turn by π about x.
void to_frd(const std::array<double, 3>& v, float out[3]) {
  out[0] = static_cast<float>(v[0]);
  out[1] = static_cast<float>(-v[1]);
  out[2] = static_cast<float>(-v[2]);
}

std::array<double, 3> rotate_to_body(const std::array<double, 4>& q, const std::array<double, 3>& v) {
  // v_body = R(q)ᵀ v_world, q = (w, x, y, z) body → world.
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) out[i] = r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2];
  return out;
}

}  // namespace

const std::vector<std::string>& flight_log_formats() {
  static const std::vector<std::string> formats = {
      "vehicle_local_position:uint64_t timestamp;uint64_t ref_timestamp;double ref_lat;double ref_lon;float x;float y;"
      "float z;float[2] delta_xy;float delta_z;float vx;float vy;float vz;float z_deriv;float[2] delta_vxy;"
      "float delta_vz;float ax;float ay;float az;float heading;float delta_heading;float ref_alt;float dist_bottom;"
      "float eph;float epv;float evh;float evv;float vxy_max;float vz_max;float hagl_min;float hagl_max;bool xy_valid;"
      "bool z_valid;bool v_xy_valid;bool v_z_valid;uint8_t xy_reset_counter;uint8_t z_reset_counter;"
      "uint8_t vxy_reset_counter;uint8_t vz_reset_counter;uint8_t heading_reset_counter;bool xy_global;bool z_global;"
      "bool dist_bottom_valid;uint8_t[4] _padding0;",
      "vehicle_attitude:uint64_t timestamp;float[4] q;float[4] delta_q_reset;uint8_t quat_reset_counter;"
      "uint8_t[7] _padding0;",
      "vehicle_angular_velocity:uint64_t timestamp;uint64_t timestamp_sample;float[3] xyz;uint8_t[4] _padding0;",
      "vehicle_rates_setpoint:uint64_t timestamp;float roll;float pitch;float yaw;float[3] thrust_body;",
      "actuator_motors:uint64_t timestamp;uint64_t timestamp_sample;float[12] control;uint16_t reversible_flags;"
      "uint8_t[6] _padding0;",
      "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
      "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;"
      "uint8_t accelerometer_clipping;uint8_t[3] _padding0;",
      "recoil_shot:uint64_t timestamp;float[3] force_n;float[3] impulse_n_s;float trigger;uint8_t active;"
      "uint8_t[3] _padding0;",
  };
  return formats;
}

FlightLogSetup flight_log_setup(const Scenario& scenario, const std::string& policy, const std::string& episode,
                                double accelerometer_noise_m_s2, uint64_t noise_seed) {
  FlightLogSetup s;
  s.scenario = scenario.name;
  s.policy = policy;
  s.episode = episode;
  s.policy_dt_s = scenario.timing.policy_dt_s;
  s.mass_kg = scenario.airframe.mass_kg;
  s.gravity_m_s2 = scenario.airframe.gravity_m_s2;
  s.rotor_count = scenario.airframe.rotor_count();
  s.max_rotor_speed_rad_s = scenario.airframe.max_rotor_speed_rad_s;
  s.max_rotor_thrust_n = scenario.airframe.max_rotor_thrust_n();
  s.yaw_rate_rad_s = scenario.action.yaw_rate_rad_s;
  s.imu_noise = {accelerometer_noise_m_s2, scenario.observation.body_rate_noise_rad_s, noise_seed};
  return s;
}

FlightLogWriter::FlightLogWriter(std::ostream& out, FlightLogSetup setup)
    : setup_(std::move(setup)), ulog_(out, 0), noise_(setup_.imu_noise.seed) {
  ulog_.info("sys_name", "recoil");
  ulog_.info("ver_hw", "RECOIL_SIM");
  ulog_.info("ver_sw", "recoil 0.1.0");
  ulog_.info("recoil_scenario", setup_.scenario);
  ulog_.info("recoil_policy", setup_.policy);
  ulog_.info("recoil_episode", setup_.episode);
  ulog_.info("recoil_mass_kg", std::to_string(setup_.mass_kg));
  // PX4's hover thrust parameter: the normalised collective thrust that holds the weight.
  ulog_.parameter("MPC_THR_HOVER", static_cast<float>(setup_.mass_kg * setup_.gravity_m_s2 /
                                                      (setup_.rotor_count * setup_.max_rotor_thrust_n)));
  for (const std::string& f : flight_log_formats()) ulog_.format(f);
  local_position_ = ulog_.subscribe("vehicle_local_position");
  attitude_ = ulog_.subscribe("vehicle_attitude");
  angular_velocity_ = ulog_.subscribe("vehicle_angular_velocity");
  rates_setpoint_ = ulog_.subscribe("vehicle_rates_setpoint");
  motors_ = ulog_.subscribe("actuator_motors");
  sensors_ = ulog_.subscribe("sensor_combined");
  shot_ = ulog_.subscribe("recoil_shot");
  ulog_.log(kUlogLevelInfo, 0, "recoil: " + setup_.scenario + ", " + setup_.policy + ", " + setup_.episode);
}

uint64_t FlightLogWriter::stamp(double t_s) const { return static_cast<uint64_t>(std::llround(t_s * 1e6)); }

void FlightLogWriter::add_step(const TimeseriesRow& row) {
  const uint64_t t = stamp(row.t_s);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // The mean acceleration over the step that ended now (world frame, z up), from the velocities.
  std::array<double, 3> accel{nan, nan, nan};
  if (have_previous_ && row.t_s > previous_.t_s)
    for (int k = 0; k < 3; ++k) accel[k] = (row.velocity_m_s[k] - previous_.velocity_m_s[k]) / (row.t_s - previous_.t_s);

  VehicleLocalPosition p{};
  p.timestamp = p.ref_timestamp = t;
  float v[3];
  to_frd(row.position_m, v);
  p.x = v[0], p.y = v[1], p.z = v[2];
  to_frd(row.velocity_m_s, v);
  p.vx = v[0], p.vy = v[1], p.vz = v[2], p.z_deriv = v[2];
  to_frd(accel, v);
  p.ax = v[0], p.ay = v[1], p.az = v[2];
  const auto& q = row.attitude_wxyz;
  const float qn[4] = {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(-q[2]),
                       static_cast<float>(-q[3])};
  p.heading = std::atan2(2.f * (qn[0] * qn[3] + qn[1] * qn[2]), 1.f - 2.f * (qn[2] * qn[2] + qn[3] * qn[3]));
  p.dist_bottom = nan, p.vxy_max = p.vz_max = p.hagl_min = p.hagl_max = nan;
  p.xy_valid = p.z_valid = p.v_xy_valid = p.v_z_valid = 1;
  ulog_.record(local_position_, p, logged_size<VehicleLocalPosition>(4));

  VehicleAttitude a{};
  a.timestamp = t;
  for (int k = 0; k < 4; ++k) a.q[k] = qn[k];
  ulog_.record(attitude_, a, logged_size<VehicleAttitude>(7));

  VehicleAngularVelocity w{};
  w.timestamp = w.timestamp_sample = t;
  to_frd(row.body_rate_rad_s, w.xyz);
  ulog_.record(angular_velocity_, w, logged_size<VehicleAngularVelocity>(4));

  VehicleRatesSetpoint r{};
  r.timestamp = t;
  r.roll = static_cast<float>(row.body_rate_cmd_rad_s[0]);
  r.pitch = static_cast<float>(-row.body_rate_cmd_rad_s[1]);
  r.yaw = static_cast<float>(-setup_.yaw_rate_rad_s);
  const double max_thrust_n = setup_.rotor_count * setup_.max_rotor_thrust_n;
  r.thrust_body[2] = static_cast<float>(-(row.thrust_cmd_n + setup_.mass_kg * setup_.gravity_m_s2) / max_thrust_n);
  ulog_.record(rates_setpoint_, r);

  // The rotor speeds at the end of the step, as normalised thrusts (Ω/Ω̄)².
  ActuatorMotors m{};
  m.timestamp = m.timestamp_sample = stamp(row.t_s + setup_.policy_dt_s);
  for (int k = 0; k < 12; ++k) m.control[k] = nan;
  const size_t logged_rotors = std::min<size_t>({setup_.rotor_count, 12, row.rotor_speed_rad_s.size()});
  for (size_t k = 0; k < logged_rotors; ++k) {
    const double s = row.rotor_speed_rad_s[k] / setup_.max_rotor_speed_rad_s;
    m.control[k] = static_cast<float>(s * s);
  }
  ulog_.record(motors_, m, logged_size<ActuatorMotors>(6));

  // The IMU: the mean specific force over the step that ended now, and the body rate now.
  if (have_previous_ && row.t_s > previous_.t_s) {
    SensorCombined s{};
    s.timestamp = t;
    // The attitude halfway through the step (normalised sum of the two, same hemisphere).
    std::array<double, 4> mid{};
    const double sign = (q[0] * previous_.attitude_wxyz[0] + q[1] * previous_.attitude_wxyz[1] +
                         q[2] * previous_.attitude_wxyz[2] + q[3] * previous_.attitude_wxyz[3]) < 0 ? -1 : 1;
    double norm = 0;
    for (int k = 0; k < 4; ++k) norm += std::pow(mid[k] = previous_.attitude_wxyz[k] + sign * q[k], 2);
    for (int k = 0; k < 4; ++k) mid[k] /= std::sqrt(norm);
    const std::array<double, 3> specific_world{accel[0], accel[1], accel[2] + setup_.gravity_m_s2};
    std::array<double, 3> f = rotate_to_body(mid, specific_world), rate = row.body_rate_rad_s;
    for (int k = 0; k < 3; ++k) {
      f[k] += setup_.imu_noise.accelerometer_m_s2 * gauss_(noise_);
      rate[k] += setup_.imu_noise.gyro_rad_s * gauss_(noise_);
    }
    to_frd(f, s.accelerometer_m_s2);
    to_frd(rate, s.gyro_rad);
    s.gyro_integral_dt = s.accelerometer_integral_dt = static_cast<uint32_t>(stamp(row.t_s - previous_.t_s));
    ulog_.record(sensors_, s, logged_size<SensorCombined>(3));
  }

  // The shot: the disturbance's mean force over the step that starts now, and its impulse so far.
  RecoilShot shot{};
  shot.timestamp = t;
  to_frd(row.force_body_n, shot.force_n);
  for (int k = 0; k < 3; ++k) shot.impulse_n_s[k] = static_cast<float>(impulse_frd_n_s_[k] += shot.force_n[k] * setup_.policy_dt_s);
  shot.trigger = static_cast<float>(row.trigger);
  const double force = std::sqrt(row.force_body_n[0] * row.force_body_n[0] + row.force_body_n[1] * row.force_body_n[1] +
                                 row.force_body_n[2] * row.force_body_n[2]);
  shot.active = force > 0;
  ulog_.record(shot_, shot, logged_size<RecoilShot>(3));
  char line[160];
  if (row.trigger > 0.5 && !warned_) {
    warned_ = true;
    std::snprintf(line, sizeof line, "recoil: warning on at t = %.3f s", row.t_s);
    ulog_.log(kUlogLevelInfo, t, line);
  }
  if (shot.active && !shot_seen_) {
    shot_seen_ = true;
    std::snprintf(line, sizeof line, "recoil: shot at t = %.3f s, %.0f N", row.t_s, force);
    ulog_.log(kUlogLevelWarning, t, line);
  }
  previous_ = row;
  have_previous_ = true;
}

void FlightLogWriter::finish(const std::string& how_it_ended) {
  if (!how_it_ended.empty()) ulog_.log(kUlogLevelInfo, have_previous_ ? stamp(previous_.t_s) : 0, "recoil: " + how_it_ended);
}

}  // namespace recoil::px4
