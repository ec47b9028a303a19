// `recoil sitl`: the lockstep loop with PX4 (recoil/px4/sitl.hpp).
#include "recoil/px4/sitl.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/pipeline/rollout.hpp"
#include "recoil/px4/tcp_link.hpp"
#include "recoil/px4/ulog_flight_log.hpp"

namespace recoil::px4 {

namespace {

// The timeseries kept in memory and written only at the end, so that a
// flight that fails leaves no file behind (10 s at 1 kHz is about 4 MB).
// With `flight_log`, the same rows, typed, also become the PX4 flight log
// (about 220 bytes a step more): the state is recorded once for both.
class TimeseriesSitlRecorder final : public SitlRecorder {
 public:
  TimeseriesSitlRecorder(VecEnv& env, std::string out_dir, bool flight_log)
      : env_(env), out_dir_(std::move(out_dir)), flight_log_(flight_log), recorder_(env),
        text_(timeseries_columns(env.rotor_count()) + "\n") {}
  void before_step(const VecEnv& env) override { recorder_.before_step(env, 1); }
  void after_step(const VecEnv& env) override { recorder_.after_step(env, text_, flight_log_ ? &rows_ : nullptr); }
  void commit() override {
    std::filesystem::create_directories(out_dir_);
    OutputFile timeseries(out_dir_ + "/timeseries.csv");
    OutputFile resolved(out_dir_ + "/scenario.toml");
    timeseries.stream() << text_;
    resolved.stream() << "# Resolved by `recoil sitl` from " << env_.scenario().file
                      << " (one environment, one step per physics sub-step): every value, defaults included.\n"
                      << toml::toml_formatter(resolved_scenario(env_), toml::toml_formatter::default_flags |
                                                                           toml::format_flags::relaxed_float_precision)
                      << "\n";
    std::optional<FlightLogFolder> logs;
    if (flight_log_) {
      logs.emplace(out_dir_);
      logs->write(flight_log_file_stem("sitl", "env0_episode0"),
                  flight_log_setup(env_.scenario(), "sitl", "env0_episode0"), rows_);
    }
    timeseries.commit();
    resolved.commit();
    if (logs) logs->commit();
    write_provenance(out_dir_, {{"", plugins_in_use(env_)}});
    write_data_dictionary(out_dir_, {"timeseries.csv"}, env_.rotor_count());
  }

 private:
  VecEnv& env_;
  std::string out_dir_;
  bool flight_log_;
  TimeseriesRecorder recorder_;
  std::string text_;
  std::vector<TimeseriesRow> rows_;
};

SitlState state_of(const VecEnv& env, const std::array<double, 3>& previous_velocity, bool first_step) {
  const EnvBuffers& b = env.buffers();
  SitlState s;
  s.time_s = b.time_s[0];
  for (int k = 0; k < 3; ++k) {
    s.position_m[k] = b.position_m[k];
    s.velocity_m_s[k] = b.velocity_m_s[k];
    s.body_rate_rad_s[k] = b.body_rate_rad_s[k];
    s.acceleration_m_s2[k] = first_step ? 0.0 : (b.velocity_m_s[k] - previous_velocity[k]) / env.scenario().timing.policy_dt_s;
  }
  for (int k = 0; k < 4; ++k) s.attitude_wxyz[k] = b.attitude_wxyz[k];
  s.trigger = b.trigger[0];
  return s;
}

std::string at_time(const SitlState& s, uint64_t step) {
  char text[64];
  std::snprintf(text, sizeof text, " at t = %.3f s (step %llu)", s.time_s, static_cast<unsigned long long>(step));
  return text;
}

}  // namespace

std::unique_ptr<SitlRecorder> timeseries_recorder(VecEnv& env, const std::string& out_dir, bool flight_log) {
  return std::make_unique<TimeseriesSitlRecorder>(env, out_dir, flight_log);
}

Scenario sitl_scenario(const Scenario& scenario) {
  Scenario s = scenario;
  s.num_envs = 1;
  s.threads = 1;
  s.episodes = 1;
  const uint32_t substeps = s.timing.physics_substeps;
  s.timing.policy_dt_s = s.timing.physics_dt_s();
  s.timing.physics_substeps = 1;
  s.timing.episode_steps *= substeps;
  s.action.latency_min_steps *= substeps;
  s.action.latency_max_steps *= substeps;
  s.observation.history_every_steps = substeps;  // the policy's frames stay one policy step apart
  return s;
}

SitlResult run_sitl(const Scenario& scenario, PluginRegistry& registry, const SitlOptions& options,
                    const std::function<std::vector<std::unique_ptr<SitlRecorder>>(VecEnv&)>& make_recorders) {
  const Scenario s = sitl_scenario(scenario);
  const SitlConfig config = read_sitl_config(s);
  TcpServer server(options.port);  // a port in use fails before anything else is built
  const bool offboard = options.offboard_udp_port != 0;
  VecEnv env(s, registry, /*load_policy=*/offboard);
  env.set_host_rotor_commands(true);
  std::vector<std::unique_ptr<SitlRecorder>> recorders;
  if (make_recorders) recorders = make_recorders(env);

  std::unique_ptr<UdpSender> warning_link;
  if (options.warning_udp_port != 0) warning_link = std::make_unique<UdpSender>(options.warning_udp_port);
  uint8_t warning_sequence = 0;
  std::unique_ptr<UdpSender> offboard_link;
  if (offboard) offboard_link = std::make_unique<UdpSender>(options.offboard_udp_port);
  uint8_t offboard_sequence = 0;
  const uint32_t policy_every = scenario.timing.physics_substeps;  // the scenario's own policy rate
  // The rotors' largest collective thrust, for SET_ATTITUDE_TARGET's normalised thrust.
  const double max_thrust_n = env.rotor_count() * s.airframe.thrust_coefficient * config.motor_max_rad_s * config.motor_max_rad_s;
  if (options.on_listening) options.on_listening(server.port());
  server.accept_client(options.connect_timeout_s);
  const auto start = std::chrono::steady_clock::now();

  const double dt_s = s.timing.policy_dt_s;
  const uint64_t gps_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (config.gps_rate_hz * dt_s))));
  const double gravity = s.airframe.gravity_m_s2;
  SensorNoise noise(stream_seed(s.seed, 0x5117, 0));
  const uint32_t rotors = env.rotor_count();
  EnvBuffers& b = env.buffers();

  SitlResult result;
  mavlink::FrameParser parser;
  uint8_t sequence = 0;
  std::vector<uint8_t> out;
  const auto add = [&](const mavlink::Message& m) {
    const auto frame = mavlink::encode_frame(m, {sequence++, 1, 1});
    out.insert(out.end(), frame.begin(), frame.end());
    ++result.frames_sent;
  };
  {
    mavlink::Message heartbeat(mavlink::message("HEARTBEAT"));
    heartbeat.set("type", 2);  // MAV_TYPE_QUADROTOR
    heartbeat.set("autopilot", 8);  // MAV_AUTOPILOT_INVALID: not a flight controller
    heartbeat.set("mavlink_version", 3);
    add(heartbeat);
  }

  env.reset_all();
  std::array<double, 3> previous_velocity{};
  std::vector<uint8_t> buffer(4096);
  for (uint64_t step = 0;; ++step) {
    const SitlState state = state_of(env, previous_velocity, step == 0);
    if (offboard && step % policy_every == 0) {
      env.act();
      const float* a = b.action.data();
      const auto clamped = [](float x) { return std::clamp(x, -1.f, 1.f); };
      const double thrust_n = s.action.thrust_command_n(clamped(a[0])) + s.airframe.mass_kg * gravity;
      const std::array<double, 3> rates = {s.action.body_rate_command_rad_s(clamped(a[1])),
                                           s.action.body_rate_command_rad_s(clamped(a[2])), s.action.yaw_rate_rad_s};
      offboard_link->send(mavlink::encode_frame(attitude_target(state, rates, thrust_n / max_thrust_n),
                                                {offboard_sequence++, 1, 191}));  // 191: an onboard computer
    }
    add(hil_sensor(state, config, gravity, noise));
    if (step % gps_every == 0) add(hil_gps(state, config));
    add(hil_state_quaternion(state, config, gravity));
    const mavlink::Message warning = warning_message(state);
    add(warning);
    if (warning_link) warning_link->send(mavlink::encode_frame(warning, {warning_sequence++, 1, 1}));
    server.send(out);
    out.clear();

    // Lockstep: nothing moves until PX4 answers with its actuator outputs.
    std::optional<mavlink::Message> controls;
    for (;;) {
      while (auto got = parser.next()) {
        ++result.frames_received;
        using Kind = mavlink::Received::Kind;
        if (got->kind == Kind::message && got->message_id == 93) {
          controls = std::move(got->message);  // the newest answer counts
          ++result.actuator_replies;
        } else if (got->kind == Kind::message || got->kind == Kind::unknown) {
          ++result.other_frames;
        } else {
          throw LinkError("the peer sent " +
                          (got->kind == Kind::garbage ? std::to_string(got->skipped_bytes) + " " : std::string("a frame with ")) +
                          std::string(mavlink::kind_name(got->kind)) +
                          (got->kind == Kind::garbage ? "" : " (message id " + std::to_string(got->message_id) + ")") +
                          at_time(state, step));
        }
      }
      if (controls) break;
      const size_t n = server.receive(buffer, options.reply_timeout_s);
      if (n == 0) throw LinkError("the peer disconnected" + at_time(state, step) + ", before answering HIL_SENSOR");
      parser.feed(std::span<const uint8_t>(buffer.data(), n));
    }

    const bool armed = (static_cast<uint32_t>(controls->get("mode")) & kModeFlagSafetyArmed) != 0;
    for (uint32_t r = 0; r < rotors; ++r)
      b.rotor_speed_cmd_rad_s[r] = motor_speed_rad_s(controls->get("controls", config.motor_channels[r] - 1), armed,
                                                     config.motor_idle_rad_s, config.motor_max_rad_s);
    for (int k = 0; k < 3; ++k) previous_velocity[k] = b.velocity_m_s[k];
    for (auto& r : recorders) r->before_step(env);
    env.step();
    for (auto& r : recorders) r->after_step(env);
    ++result.steps;
    if (!env.ended_episodes().empty()) {
      result.episode = env.ended_episodes().front();
      break;
    }
  }
  result.simulated_s = static_cast<double>(result.steps) * dt_s;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (auto& r : recorders) r->commit();
  return result;
}

}  // namespace recoil::px4
