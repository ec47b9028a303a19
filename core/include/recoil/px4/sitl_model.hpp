// What `recoil sitl` tells PX4 and how it reads PX4's answer: the scenario's
// [sitl] table, the frames, the sensor messages built from the simulated
// state, and the motor model that turns normalised motor outputs into rotor
// speed commands (docs/px4.md).
//
// Frames: recoil's world is taken as north-west-up (x north, y west, z up)
// and its body as forward-left-up; PX4's are north-east-down and
// forward-right-down. Both differ by a half turn about x, so a vector maps as
// (x, −y, −z) and the attitude quaternion (w, x, y, z) as (w, x, −y, −z).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/px4/mavlink.hpp"
#include "recoil/px4/motor_model.hpp"

namespace recoil::px4 {

// The [sitl] table of a scenario (docs/scenarios.md).
struct SitlConfig {
  double home_latitude_deg = 47.397742;   // PX4's default home (Zurich)
  double home_longitude_deg = 8.545594;
  double home_altitude_m = 488.0;         // above mean sea level, at the set point
  std::array<double, 3> magnetic_field_ned_gauss = {0.21523, 0.00771, 0.42741};
  double gps_rate_hz = 10.0;
  // Gaussian σ of the sensor noise; gyro_noise_rad_s defaults to observation.body_rate_noise_rad_s.
  double accel_noise_m_s2 = 0.0, gyro_noise_rad_s = 0.0, mag_noise_gauss = 0.0, baro_noise_hpa = 0.0;
  // Motor model: an armed output u in [0, 1] commands idle + u (max − idle) rad/s.
  double motor_idle_rad_s = 0.0;
  double motor_max_rad_s = 0.0;              // default: airframe.max_rotor_speed_rad_s
  std::vector<uint32_t> motor_channels;     // [rotor_count] PX4 output (1-based) of each recoil rotor
};

// Reads scenario.document's [sitl] table; throws ScenarioError naming file:line: sitl.key.
SitlConfig read_sitl_config(const Scenario& scenario);

// The simulated state of one environment at one instant, recoil's frames.
struct SitlState {
  double time_s = 0;
  std::array<double, 3> position_m{}, velocity_m_s{};  // world (NWU), relative to the set point
  std::array<double, 4> attitude_wxyz{};               // body → world
  std::array<double, 3> body_rate_rad_s{};             // body (FLU)
  std::array<double, 3> acceleration_m_s2{};           // world, mean over the last step
  double trigger = 0;                                  // o_t, the warning
};

// PX4's time stamps: microseconds from a start of 1 s (PX4 reads 0 as "never").
inline constexpr uint64_t kSitlTimeOffsetUs = 1000000;
inline uint64_t sitl_time_us(double time_s) { return kSitlTimeOffsetUs + static_cast<uint64_t>(std::llround(time_s * 1e6)); }

// Gaussian draws for the sensor noise from one splitmix64 stream (Box–Muller).
class SensorNoise {
 public:
  explicit SensorNoise(uint64_t seed) : state_(seed) {}
  double gaussian(double sigma);

 private:
  uint64_t state_;
};

// The messages of one simulation step. The noise is drawn in a fixed order
// (accel, gyro, mag, baro), so a seed gives the same stream every run.
mavlink::Message hil_sensor(const SitlState& state, const SitlConfig& config, double gravity_m_s2, SensorNoise& noise);
mavlink::Message hil_gps(const SitlState& state, const SitlConfig& config);
mavlink::Message hil_state_quaternion(const SitlState& state, const SitlConfig& config, double gravity_m_s2);
// The warning o_t as NAMED_VALUE_FLOAT "RCL_WARN" (an onboard policy reads it).
mavlink::Message warning_message(const SitlState& state);
inline constexpr const char* kWarningName = "RCL_WARN";
// The companion-computer route: body-rate references (recoil's body frame,
// rad/s) and the collective thrust as a fraction of the rotors' largest, as
// SET_ATTITUDE_TARGET with the attitude ignored.
inline constexpr uint32_t kAttitudeTargetIgnoreAttitude = 128;
mavlink::Message attitude_target(const SitlState& state, const std::array<double, 3>& body_rate_ref_rad_s,
                                 double thrust_fraction);

}  // namespace recoil::px4
