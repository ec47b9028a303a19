// A simulated flight as a PX4 flight log (.ulg): PX4's topic names and the
// formats of a PX4 v1.11 log (the ones of tests/fixtures/px4_logs/
// sample_log_small.ulg, actuator_motors as PX4 v1.14 logs it), so Flight
// Review, PlotJuggler and Foxglove open it beside a real flight. One file is
// one episode of one policy (docs/ulog.md).
//
// PX4's frames: the world is NED (x north, y east, z down), the body FRD
// (x forward, y right, z down). recoil's world is z up and its body x forward,
// z up (docs/model.md), so both turn by π about x: (x, y, z) → (x, −y, −z), a
// quaternion (w, x, y, z) → (w, x, −y, −z).
//
// The hook: one call per policy step, with the row `recoil rollout` writes to
// timeseries.csv (rollout.hpp: the state at t before the step, the action, the
// trigger, the step's mean disturbance force and the rotor speeds after it):
//   FlightLogWriter log(file, flight_log_setup(scenario, "it_policy", "episode 0"));
//   for (each step) log.add_step(row);
//   log.finish();
// What each topic holds, at which timestamp: docs/ulog.md.
#pragma once

#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/rollout.hpp"
#include "recoil/px4/ulog_writer.hpp"

namespace recoil::px4 {

// White noise on the logged IMU (sensor_combined), Gaussian σ per axis.
struct ImuNoise {
  double accelerometer_m_s2 = 0;
  double gyro_rad_s = 0;
  uint64_t seed = 1;
};

struct FlightLogSetup {
  std::string scenario, policy, episode;  // names, into the log's information messages
  double policy_dt_s = 0.01;
  double mass_kg = 3.1, gravity_m_s2 = 9.81;
  uint32_t rotor_count = 4;
  double max_rotor_speed_rad_s = 800, max_rotor_thrust_n = 16;
  double yaw_rate_rad_s = 0;  // the yaw-rate set point (recoil's body z up)
  ImuNoise imu_noise;
};

// The setup for a scenario's airframe and timing; the gyro noise is the
// scenario's observation.body_rate_noise_rad_s, the accelerometer's `accelerometer_noise_m_s2`.
FlightLogSetup flight_log_setup(const Scenario& scenario, const std::string& policy, const std::string& episode,
                                double accelerometer_noise_m_s2 = 0, uint64_t noise_seed = 1);

// The formats this writer logs, as 'F' messages carry them.
const std::vector<std::string>& flight_log_formats();

class FlightLogWriter {
 public:
  FlightLogWriter(std::ostream& out, FlightLogSetup setup);
  // One policy step, in time order.
  void add_step(const TimeseriesRow& row);
  // The last logged line ("episode ended at ..."); nothing is written after it.
  void finish(const std::string& how_it_ended = "");

 private:
  uint64_t stamp(double t_s) const;

  FlightLogSetup setup_;
  UlogWriter ulog_;
  uint16_t local_position_, attitude_, angular_velocity_, rates_setpoint_, motors_, sensors_, shot_;
  bool have_previous_ = false, shot_seen_ = false, warned_ = false;
  TimeseriesRow previous_{};
  double impulse_frd_n_s_[3] = {0, 0, 0};
  std::mt19937_64 noise_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

// The flight logs of a run: DIR/ulog/<name>.ulg, one per episode and policy.
// They are written into DIR/ulog.partial/ as they come and the folder is
// renamed to DIR/ulog by commit(), replacing an earlier one, so a failed run
// leaves no folder of logs that looks complete; an uncommitted folder is
// removed on destruction, and a stale one (of a killed run) on construction.
class FlightLogFolder {
 public:
  explicit FlightLogFolder(const std::string& run_dir);
  ~FlightLogFolder();
  FlightLogFolder(const FlightLogFolder&) = delete;
  FlightLogFolder& operator=(const FlightLogFolder&) = delete;
  // One episode's rows as DIR/ulog/<file_stem>.ulg; throws on a write error.
  void write(const std::string& file_stem, const FlightLogSetup& setup, const std::vector<TimeseriesRow>& rows,
             const std::string& how_it_ended = "");
  void commit();
  size_t files() const { return files_; }

 private:
  std::string final_, partial_;
  size_t files_ = 0;
  bool committed_ = false;
};

// "it_policy" → "it_policy"; other characters than letters, digits, '-', '_', '.' become '_'.
std::string flight_log_file_stem(const std::string& policy, const std::string& episode);

}  // namespace recoil::px4
