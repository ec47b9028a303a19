// `recoil identify LOG.ulg`: what a scenario needs, estimated from a flight
// log (PX4's or one `recoil rollout --ulog` wrote), each with its uncertainty
// and the time window it came from (docs/ulog.md, "Identify"):
//   - the hover thrust (normalised collective thrust that holds the weight),
//     and with the mass the thrust coefficient c_f = m g / (N u_h Ω̄²);
//   - the IMU noise (gyro and accelerometer σ), for the observation noise;
//   - the rate loop's response, a first-order lag τ after a dead time L,
//     for airframe.rotor_time_constant_s and action.latency_steps;
//   - each shot: the impulse and duration of a kick along body x, from the
//     accelerometer (m ∫ a_x dt over the burst).
// A quantity the log cannot give (no such topic, no window where it is seen)
// is `found = false` with the reason; identify() throws UlogError, naming the
// file, only when the log holds none of them.
#pragma once

#include <string>
#include <vector>

#include "recoil/px4/ulog_reader.hpp"

namespace recoil::px4 {

struct Estimate {
  bool found = false;
  double value = 0, uncertainty = 0;  // uncertainty: one standard error (docs/ulog.md says how each is had)
  double t_start_s = 0, t_end_s = 0;  // the window, log time
  std::string source;                 // the topics and fields it came from, or why it was not found
};

struct ShotEstimate {
  Estimate impulse_n_s;  // along body x (FRD), N s (negative: a kick backwards)
  Estimate duration_s;
  double peak_force_n = 0;
};

struct IdentifyOptions {
  double mass_kg = 0;  // 0: not given (no thrust coefficient, no impulse in N s)
  double max_rotor_speed_rad_s = 800;
  unsigned rotor_count = 4;
  double policy_dt_s = 0.01;  // for action.latency_steps
  double gravity_m_s2 = 9.81;
};

struct Identification {
  std::string log;
  Estimate hover_thrust;  // normalised, 0..1
  Estimate thrust_coefficient;
  Estimate gyro_noise_rad_s, accelerometer_noise_m_s2;
  Estimate rate_latency_s, rate_time_constant_s;
  double rate_sample_s = 0;  // the set point's sample interval the fit ran at
  std::vector<ShotEstimate> shots;
};

Identification identify(const UlogFile& log, const IdentifyOptions& options);

// The scenario keys the estimates give, as a TOML fragment (with a comment per
// key naming its estimate and window); keys whose estimate was not found are left out.
std::string scenario_fragment(const Identification& id, const IdentifyOptions& options);

// The estimates as text, one line each, for the terminal.
std::string identification_report(const Identification& id);

}  // namespace recoil::px4
