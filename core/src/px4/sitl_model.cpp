// The [sitl] table, the sensor messages from the simulated state, and the
// noise (recoil/px4/sitl_model.hpp).
#include "recoil/px4/sitl_model.hpp"

#include <numbers>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/rotation.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil::px4 {

namespace {

// recoil (NWU world, FLU body) → PX4 (NED, FRD): a half turn about x.
std::array<double, 3> to_px4(const std::array<double, 3>& v) { return {v[0], -v[1], -v[2]}; }

// World-frame vector into the body frame (the inverse rotation), recoil's frames.
std::array<double, 3> world_to_body(const std::array<double, 4>& q, const std::array<double, 3>& v) {
  const double conjugate[4] = {q[0], -q[1], -q[2], -q[3]};
  std::array<double, 3> out{};
  rotate_by_quaternion(conjugate, v.data(), out.data());
  return out;
}

constexpr double kEarthRadiusM = 6378137.0;  // WGS84 equatorial; a flat-earth projection around home

struct Geodetic {
  double latitude_deg, longitude_deg, altitude_m;
};

Geodetic geodetic(const SitlState& state, const SitlConfig& config) {
  const double north = state.position_m[0], east = -state.position_m[1];
  const double lat0 = config.home_latitude_deg * std::numbers::pi / 180.0;
  return {config.home_latitude_deg + north / kEarthRadiusM * 180.0 / std::numbers::pi,
          config.home_longitude_deg + east / (kEarthRadiusM * std::cos(lat0)) * 180.0 / std::numbers::pi,
          config.home_altitude_m + state.position_m[2]};
}

// Specific force (what an accelerometer reads), body frame FLU: R^T (a − g).
std::array<double, 3> specific_force_body(const SitlState& state, double gravity_m_s2) {
  const std::array<double, 3> f = {state.acceleration_m_s2[0], state.acceleration_m_s2[1],
                                   state.acceleration_m_s2[2] + gravity_m_s2};
  return world_to_body(state.attitude_wxyz, f);
}

}  // namespace

double SensorNoise::gaussian(double sigma) {
  if (sigma == 0) return 0;
  // Box–Muller from two draws; 1 − u keeps the logarithm finite.
  const double u1 = 1.0 - recoil_rng_uniform(&state_), u2 = recoil_rng_uniform(&state_);
  return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

SitlConfig read_sitl_config(const Scenario& scenario) {
  SitlConfig c;
  Diagnostics diagnostics;
  toml::table resolved;
  const toml::table* table = scenario.document["sitl"].as_table();
  TableReader r(table, "sitl", scenario.file, diagnostics, resolved);
  c.home_latitude_deg = r.number("home_latitude_deg", c.home_latitude_deg, Range::between(-89.0, 89.0));
  c.home_longitude_deg = r.number("home_longitude_deg", c.home_longitude_deg, Range::between(-180.0, 180.0));
  c.home_altitude_m = r.number("home_altitude_m", c.home_altitude_m, Range::between(-500.0, 9000.0));
  c.magnetic_field_ned_gauss = r.vec3("magnetic_field_ned_gauss", c.magnetic_field_ned_gauss, Range::between(-1.0, 1.0));
  c.gps_rate_hz = r.number("gps_rate_hz", c.gps_rate_hz, Range::positive());
  c.accel_noise_m_s2 = r.number("accel_noise_m_s2", 0.0, Range::non_negative());
  c.gyro_noise_rad_s = r.number("gyro_noise_rad_s", scenario.observation.body_rate_noise_rad_s, Range::non_negative());
  c.mag_noise_gauss = r.number("mag_noise_gauss", 0.0, Range::non_negative());
  c.baro_noise_hpa = r.number("baro_noise_hpa", 0.0, Range::non_negative());
  const double max_speed = scenario.airframe.max_rotor_speed_rad_s;
  c.motor_idle_rad_s = r.number("motor_idle_rad_s", 0.0, Range::between(0.0, max_speed));
  c.motor_max_rad_s = r.number("motor_max_rad_s", max_speed, Range::between(0.0, max_speed));
  if (c.motor_max_rad_s <= c.motor_idle_rad_s)
    diagnostics.error(r.location("motor_max_rad_s") + ": must be above sitl.motor_idle_rad_s");

  const uint32_t rotors = static_cast<uint32_t>(scenario.airframe.rotor_count());
  if (const toml::node* node = r.take("motor_channels")) {
    const toml::array* list = node->as_array();
    bool ok = list && list->size() == rotors;
    for (size_t i = 0; ok && i < list->size(); ++i) {
      const auto v = (*list)[i].value<int64_t>();
      ok = v && (*list)[i].is_integer() && *v >= 1 && *v <= 16;
      if (ok) c.motor_channels.push_back(static_cast<uint32_t>(*v));
    }
    if (!ok)
      diagnostics.error(r.location("motor_channels") + ": expected " + std::to_string(rotors) +
                        " integers in 1..16, PX4's output channel of each rotor");
    // Two rotors on one output would fly one motor's command twice and drop another's.
    for (size_t i = 0; ok && i < c.motor_channels.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (c.motor_channels[i] == c.motor_channels[j]) {
          diagnostics.error(r.location("motor_channels") + ": rotors " + std::to_string(j + 1) + " and " +
                            std::to_string(i + 1) + " both read output channel " +
                            std::to_string(c.motor_channels[i]) + "; each rotor needs its own");
          ok = false;
          break;
        }
  } else if (rotors == 4 && scenario.airframe.rotor_layout == "quad_x") {
    // PX4's quadrotor x: 1 front right, 2 rear left, 3 front left, 4 rear right;
    // recoil's quad_x: 1 front left, 2 rear left, 3 rear right, 4 front right.
    c.motor_channels = {3, 2, 4, 1};
  } else {
    diagnostics.error(r.location("motor_channels") + ": required for the '" + scenario.airframe.rotor_layout +
                      "' layout (PX4's output channel of each of its " + std::to_string(rotors) + " rotors)");
  }
  toml::array channels;
  for (uint32_t ch : c.motor_channels) channels.push_back(static_cast<int64_t>(ch));
  r.resolve("motor_channels", std::move(channels));
  r.finish();
  diagnostics.throw_if_any();
  return c;
}

mavlink::Message hil_sensor(const SitlState& state, const SitlConfig& config, double gravity_m_s2, SensorNoise& noise) {
  mavlink::Message m(mavlink::message("HIL_SENSOR"));
  m.set("time_usec", static_cast<double>(sitl_time_us(state.time_s)));
  const auto accel = to_px4(specific_force_body(state, gravity_m_s2));
  const auto gyro = to_px4(state.body_rate_rad_s);
  // The earth's field, NED, into the body (FRD): the same rotation in recoil's frames.
  const auto& m_ned = config.magnetic_field_ned_gauss;
  const auto mag = to_px4(world_to_body(state.attitude_wxyz, to_px4(m_ned)));
  const char* accel_names[3] = {"xacc", "yacc", "zacc"};
  const char* gyro_names[3] = {"xgyro", "ygyro", "zgyro"};
  const char* mag_names[3] = {"xmag", "ymag", "zmag"};
  for (int k = 0; k < 3; ++k) m.set(accel_names[k], accel[k] + noise.gaussian(config.accel_noise_m_s2));
  for (int k = 0; k < 3; ++k) m.set(gyro_names[k], gyro[k] + noise.gaussian(config.gyro_noise_rad_s));
  for (int k = 0; k < 3; ++k) m.set(mag_names[k], mag[k] + noise.gaussian(config.mag_noise_gauss));
  // The international standard atmosphere below 11 km.
  const double altitude_m = geodetic(state, config).altitude_m;
  const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.25577e-5 * altitude_m, 5.25588);
  m.set("abs_pressure", pressure_hpa + noise.gaussian(config.baro_noise_hpa));
  m.set("diff_pressure", 0.0);
  m.set("pressure_alt", altitude_m);
  m.set("temperature", 15.0 - 0.0065 * altitude_m);
  m.set("fields_updated", 0x1FFF);  // accel, gyro, mag, pressures, altitude and temperature: all new
  return m;
}

mavlink::Message hil_gps(const SitlState& state, const SitlConfig& config) {
  mavlink::Message m(mavlink::message("HIL_GPS"));
  const Geodetic g = geodetic(state, config);
  const auto v = to_px4(state.velocity_m_s);  // NED
  m.set("time_usec", static_cast<double>(sitl_time_us(state.time_s)));
  m.set("fix_type", 3);
  m.set("lat", std::round(g.latitude_deg * 1e7));
  m.set("lon", std::round(g.longitude_deg * 1e7));
  m.set("alt", std::round(g.altitude_m * 1000.0));
  m.set("eph", 30);  // HDOP 0.3, VDOP 0.4: a good fix
  m.set("epv", 40);
  m.set("vel", std::round(100.0 * std::hypot(v[0], v[1])));
  m.set("vn", std::round(100.0 * v[0]));
  m.set("ve", std::round(100.0 * v[1]));
  m.set("vd", std::round(100.0 * v[2]));
  double course_deg = std::atan2(v[1], v[0]) * 180.0 / std::numbers::pi;
  if (course_deg < 0) course_deg += 360.0;
  m.set("cog", std::fmin(std::round(100.0 * course_deg), 35999.0));
  m.set("satellites_visible", 10);
  return m;
}

mavlink::Message hil_state_quaternion(const SitlState& state, const SitlConfig& config, double gravity_m_s2) {
  mavlink::Message m(mavlink::message("HIL_STATE_QUATERNION"));
  const Geodetic g = geodetic(state, config);
  const auto& q = state.attitude_wxyz;
  const double q_ned_frd[4] = {q[0], q[1], -q[2], -q[3]};
  const auto w = to_px4(state.body_rate_rad_s);
  const auto v = to_px4(state.velocity_m_s);
  const auto f = to_px4(specific_force_body(state, gravity_m_s2));
  m.set("time_usec", static_cast<double>(sitl_time_us(state.time_s)));
  for (int k = 0; k < 4; ++k) m.set("attitude_quaternion", q_ned_frd[k], k);
  m.set("rollspeed", w[0]);
  m.set("pitchspeed", w[1]);
  m.set("yawspeed", w[2]);
  m.set("lat", std::round(g.latitude_deg * 1e7));
  m.set("lon", std::round(g.longitude_deg * 1e7));
  m.set("alt", std::round(g.altitude_m * 1000.0));
  m.set("vx", std::round(100.0 * v[0]));
  m.set("vy", std::round(100.0 * v[1]));
  m.set("vz", std::round(100.0 * v[2]));
  const double speed = std::round(100.0 * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  m.set("ind_airspeed", speed);  // still air
  m.set("true_airspeed", speed);
  const char* names[3] = {"xacc", "yacc", "zacc"};
  for (int k = 0; k < 3; ++k) m.set(names[k], std::round(1000.0 * f[k] / gravity_m_s2));  // mG
  return m;
}

mavlink::Message warning_message(const SitlState& state) {
  mavlink::Message m(mavlink::message("NAMED_VALUE_FLOAT"));
  m.set("time_boot_ms", std::floor(static_cast<double>(sitl_time_us(state.time_s)) / 1000.0));
  m.set_text("name", kWarningName);
  m.set("value", state.trigger);
  return m;
}

mavlink::Message attitude_target(const SitlState& state, const std::array<double, 3>& body_rate_ref_rad_s,
                                 double thrust_fraction) {
  mavlink::Message m(mavlink::message("SET_ATTITUDE_TARGET"));
  const auto w = to_px4(body_rate_ref_rad_s);
  m.set("time_boot_ms", std::floor(static_cast<double>(sitl_time_us(state.time_s)) / 1000.0));
  m.set("target_system", 1);
  m.set("target_component", 1);
  m.set("type_mask", kAttitudeTargetIgnoreAttitude);
  m.set("q", 1.0, 0);  // ignored, but a unit quaternion
  m.set("body_roll_rate", w[0]);
  m.set("body_pitch_rate", w[1]);
  m.set("body_yaw_rate", w[2]);
  m.set("thrust", std::fmin(std::fmax(thrust_fraction, 0.0), 1.0));
  return m;
}

}  // namespace recoil::px4
