// One row of timeseries.csv, typed: what a rollout or an evaluation records
// per environment and policy step, and what the replay page and the
// recording draw (rollout.hpp has its columns and its text form).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace recoil {

// SI units, in the columns' order.
struct TimeseriesRow {
  uint32_t env = 0, episode = 0, step = 0;
  double t_s = 0;
  std::array<double, 3> position_m{}, velocity_m_s{};  // world frame, position relative to the set point
  std::array<double, 4> attitude_wxyz{};                // body → world
  std::array<double, 3> body_rate_rad_s{};
  double thrust_cmd_n = 0;                              // u_thrust: commanded collective thrust without gravity
  std::array<double, 2> body_rate_cmd_rad_s{};          // u_wx, u_wy
  double trigger = 0;                                   // o_t the policy saw
  std::array<double, 3> force_body_n{};                 // mean disturbance force over the step, body frame
  std::vector<double> rotor_speed_rad_s;                // [N] at the end of the step, the airframe's order
};

}  // namespace recoil
