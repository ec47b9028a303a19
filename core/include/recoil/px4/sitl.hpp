// `recoil sitl`: recoil as the simulator of PX4's software in the loop, in
// lockstep over TCP (docs/px4.md).
//
// One step, at the physics rate (the IMU rate):
//   state at t  →  HIL_SENSOR (+ HIL_GPS at gps_rate_hz, HIL_STATE_QUATERNION,
//   NAMED_VALUE_FLOAT "RCL_WARN" = o_t)  →  wait for HIL_ACTUATOR_CONTROLS  →
//   motor model → rotor speed commands  →  one physics step to t + dt.
// No sensor message goes out before the answer to the previous one, and the
// simulated time moves only when an answer comes: PX4's clock is ours.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/px4/sitl_model.hpp"

namespace recoil::px4 {

// Records the flight step by step; `recoil sitl` gives every recorder each
// step (the timeseries is one; a flight log would be another).
class SitlRecorder {
 public:
  virtual ~SitlRecorder() = default;
  virtual void before_step(const VecEnv& env) = 0;  // the state at t, the rotor commands just set
  virtual void after_step(const VecEnv& env) = 0;   // the state at t + dt
  virtual void commit() = 0;                        // the flight ended well: put the files in place
};

// out_dir/timeseries.csv (the columns of `recoil rollout`, one row per
// physics step) and out_dir/scenario.toml; with `flight_log`, also
// out_dir/ulog/sitl_env0_episode0.ulg, the same rows as a PX4 flight log
// (recoil/px4/ulog_flight_log.hpp). All written at the end.
std::unique_ptr<SitlRecorder> timeseries_recorder(VecEnv& env, const std::string& out_dir, bool flight_log = false);

struct SitlOptions {
  uint16_t port = 4560;             // 0: a free port (told through on_listening)
  double connect_timeout_s = 300;   // PX4 takes a while to start
  double reply_timeout_s = 10;      // the longest wait for one HIL_ACTUATOR_CONTROLS
  // Also send the warning (NAMED_VALUE_FLOAT "RCL_WARN") to this UDP port of
  // this machine, PX4's MAVLink module, which publishes it to onboard
  // modules (the simulator link reads only simulator messages). 0: off.
  uint16_t warning_udp_port = 0;
  // The companion-computer route: the scenario's policy acts at its own rate
  // (every timing.physics_substeps steps) and its action goes to this UDP
  // port of this machine as SET_ATTITUDE_TARGET (body rates and thrust), for
  // PX4's rate loop in place of rate_pid. 0: off (PX4 flies on its own).
  uint16_t offboard_udp_port = 0;
  std::function<void(uint16_t port)> on_listening;
};

struct SitlResult {
  uint64_t steps = 0;
  double simulated_s = 0, wall_s = 0;
  uint64_t frames_sent = 0, frames_received = 0, actuator_replies = 0, other_frames = 0;
  EpisodeSummary episode{};
};

// The scenario as sitl flies it: one environment on one thread, one
// episode, the policy step shortened to the physics sub-step (each step is
// one IMU sample and one actuator answer), the history's frames kept one
// policy step apart.
Scenario sitl_scenario(const Scenario& scenario);

// Flies one episode of `scenario` with PX4 (or a stand-in) as the
// controller. Throws LinkError (the port, the peer), ScenarioError ([sitl]).
SitlResult run_sitl(const Scenario& scenario, PluginRegistry& registry, const SitlOptions& options,
                    const std::function<std::vector<std::unique_ptr<SitlRecorder>>(VecEnv&)>& make_recorders = {});

}  // namespace recoil::px4
