#include "recoil/pipeline/rollout.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/replay.hpp"
#include "recoil/px4/ulog_flight_log.hpp"

namespace recoil {

const char* const kTimeseriesColumns =
    "env,episode,step,t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,u_thrust,u_wx,u_wy,trigger,fd_x,fd_y,fd_z,"
    "rotor_1,rotor_2,rotor_3,rotor_4";

std::string timeseries_columns(uint32_t rotor_count) {
  std::string columns = kTimeseriesColumns;
  columns.resize(columns.find(",rotor_1"));
  for (uint32_t k = 1; k <= rotor_count; ++k) columns += ",rotor_" + std::to_string(k);
  return columns;
}

void append_timeseries_row(std::string& out, const TimeseriesRow& row, uint32_t empty_rotor_cells) {
  out += std::to_string(row.env);
  out += ',';
  out += std::to_string(row.episode);
  out += ',';
  out += std::to_string(row.step);
  auto put = [&out](double v) {
    out += ',';
    append_number(out, v);
  };
  put(row.t_s);
  for (double v : row.position_m) put(v);
  for (double v : row.velocity_m_s) put(v);
  for (double v : row.attitude_wxyz) put(v);
  for (double v : row.body_rate_rad_s) put(v);
  put(row.thrust_cmd_n);
  for (double v : row.body_rate_cmd_rad_s) put(v);
  put(row.trigger);
  for (double v : row.force_body_n) put(v);
  for (double v : row.rotor_speed_rad_s) put(v);
  out.append(empty_rotor_cells, ',');
  out += '\n';
}

TimeseriesRecorder::TimeseriesRecorder(const VecEnv& env) : recording_(env.num_envs(), 0), rows_(env.num_envs()) {}

void TimeseriesRecorder::before_step(const VecEnv& env, uint32_t episodes_to_record) {
  const EnvBuffers& b = env.buffers();
  const ActionParams& act = env.scenario().action;
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    recording_[e] = b.episode_index[e] < episodes_to_record;
    if (!recording_[e]) continue;
    TimeseriesRow& row = rows_[e];
    row.env = e;
    row.episode = b.episode_index[e];
    row.step = b.step_in_episode[e];
    row.t_s = b.time_s[e];
    for (int k = 0; k < 3; ++k) row.position_m[k] = b.position_m[3 * e + k];
    for (int k = 0; k < 3; ++k) row.velocity_m_s[k] = b.velocity_m_s[3 * e + k];
    for (int k = 0; k < 4; ++k) row.attitude_wxyz[k] = b.attitude_wxyz[4 * e + k];
    for (int k = 0; k < 3; ++k) row.body_rate_rad_s[k] = b.body_rate_rad_s[3 * e + k];
    const float* a = &b.action[3 * e];
    // The policy's command at this step (the action before any latency delays it), as the environment scales it.
    row.thrust_cmd_n = act.thrust_command_n(std::clamp(a[0], -1.f, 1.f));
    row.body_rate_cmd_rad_s[0] = act.body_rate_command_rad_s(std::clamp(a[1], -1.f, 1.f));
    row.body_rate_cmd_rad_s[1] = act.body_rate_command_rad_s(std::clamp(a[2], -1.f, 1.f));
    row.trigger = b.trigger[e];
  }
}

void TimeseriesRecorder::after_step(const VecEnv& env, std::string& out, std::vector<TimeseriesRow>* typed) {
  const EnvBuffers& b = env.buffers();
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    if (!recording_[e]) continue;
    TimeseriesRow& row = rows_[e];
    for (int k = 0; k < 3; ++k) row.force_body_n[k] = b.step_force_body_n[3 * e + k];
    const uint32_t rotors = env.rotor_count();
    const double* speed = &b.step_rotor_speed_rad_s[static_cast<size_t>(rotors) * e];
    row.rotor_speed_rad_s.assign(speed, speed + rotors);
    append_timeseries_row(out, row);
    if (typed) typed->push_back(row);
  }
}

toml::table resolved_scenario(VecEnv& env) {
  toml::table resolved = env.scenario().resolved;
  const std::vector<PluginInstance*> disturbances = env.disturbance_plugins();
  if (toml::array* entries = resolved["disturbance"].as_array())  // [[disturbance]]
    for (size_t i = 0; i < entries->size() && i < disturbances.size(); ++i)
      if (toml::table* slot = entries->get(i)->as_table()) slot->insert_or_assign("config", disturbances[i]->config().resolved);
  for (auto kind : {RECOIL_KIND_DISTURBANCE, RECOIL_KIND_TRIGGER, RECOIL_KIND_CONTROLLER, RECOIL_KIND_POLICY}) {
    PluginInstance* plugin = env.plugin(kind);
    if (!plugin) continue;
    if (toml::table* slot = resolved[kind_name(kind)].as_table()) slot->insert_or_assign("config", plugin->config().resolved);
  }
  return resolved;
}

void check_timeseries_fits(const std::string& out_dir, uint64_t rows, const std::string& rows_are) {
  check_output_folder(out_dir);  // a file there, or a folder that cannot be made, is not a lack of space
  const uint64_t estimate = rows * kTimeseriesBytesPerRow;
  const uint64_t free = free_bytes_at(out_dir);
  if (estimate > free)
    throw std::runtime_error(out_dir + "/timeseries.csv: up to " + std::to_string(rows) + " rows (" + rows_are + "), " +
                             shortfall_text(estimate, free) + " there");
}

void check_rollout_output_fits(const Scenario& scenario, const std::string& out_dir) {
  check_timeseries_fits(out_dir,
                        static_cast<uint64_t>(scenario.num_envs) * scenario.episodes * scenario.timing.episode_steps,
                        "envs × episodes × episode_steps");
}

RolloutResult run_rollout(const Scenario& scenario, PluginRegistry& registry, const std::string& out_dir,
                          const RolloutOptions& options) {
  if (options.replay_page) check_replay_assets();       // before the work, not after
  check_rollout_output_fits(scenario, out_dir);         // before minutes of work, not when the disk is full
  VecEnv env(scenario, registry, /*load_policy=*/true);
  std::filesystem::create_directories(out_dir);
  OutputFile timeseries(out_dir + "/timeseries.csv");
  OutputFile resolved(out_dir + "/scenario.toml");

  RolloutResult result;
  TimeseriesRecorder recorder(env);
  std::string text = timeseries_columns(env.rotor_count()) + "\n";
  const uint32_t episodes = scenario.episodes;
  const uint64_t max_steps = static_cast<uint64_t>(episodes) * scenario.timing.episode_steps;
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;

  // The replay keeps tracks episode × envs + env < keep_tracks: every env's first episode first.
  const uint64_t tracks_in_run = static_cast<uint64_t>(episodes) * env.num_envs();
  const uint64_t keep_tracks = (options.replay_page || options.mcap)
                                   ? replay_episodes_that_fit(1, tracks_in_run, scenario.timing.episode_steps)
                                   : 0;
  std::vector<std::vector<TimeseriesRow>> kept(keep_tracks);
  std::vector<TimeseriesRow> typed;
  // The flight logs: each environment's rows of its current episode, written when it ends.
  std::unique_ptr<px4::FlightLogFolder> ulog;
  std::vector<std::vector<TimeseriesRow>> flight(options.ulog ? env.num_envs() : 0);
  const std::string policy_name = std::filesystem::path(scenario.policy.name_or_path).stem().string();
  if (options.ulog) ulog = std::make_unique<px4::FlightLogFolder>(out_dir);
  auto write_flight_log = [&](uint32_t e, const std::string& how_it_ended) {
    if (!ulog || flight[e].empty()) return;
    const std::string episode = "env" + std::to_string(e) + "_episode" + std::to_string(flight[e].front().episode);
    const uint64_t seed = scenario.seed * 1000003ull + static_cast<uint64_t>(flight[e].front().episode) * env.num_envs() + e;
    ulog->write(px4::flight_log_file_stem(policy_name, episode),
                px4::flight_log_setup(scenario, policy_name, episode, options.ulog_accelerometer_noise_m_s2, seed),
                flight[e], how_it_ended);
    flight[e].clear();
  };

  env.reset_all();
  std::vector<uint8_t> done(env.num_envs(), 0);
  uint32_t envs_done = 0;
  while (envs_done < env.num_envs()) {
    env.act();
    recorder.before_step(env, episodes);
    env.step();
    ++result.steps;
    typed.clear();
    recorder.after_step(env, text, keep_tracks || ulog ? &typed : nullptr);
    for (const TimeseriesRow& row : typed) {
      const uint64_t track = static_cast<uint64_t>(row.episode) * env.num_envs() + row.env;
      if (track < keep_tracks) kept[track].push_back(row);
      if (ulog) flight[row.env].push_back(row);
    }
    if (text.size() > (1u << 22)) {
      timeseries.stream() << text;
      text.clear();
    }
    for (const EpisodeSummary& ended : env.ended_episodes()) {
      if (ended.episode >= episodes) continue;
      result.episodes.push_back(ended);
      if (ended.end == EpisodeEnd::diverged) result.diverged.push_back(ended);
      write_flight_log(ended.env, std::string(episode_end_name(ended.end)) + " at t = " + std::to_string(ended.time_s) + " s");
      if (ended.episode + 1 == episodes && !done[ended.env]) {
        done[ended.env] = 1;
        ++envs_done;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (options.progress && now - last_report > std::chrono::seconds(2)) {
      last_report = now;
      std::fprintf(stderr, "rollout: step %llu of at most %llu, %u/%u environments done, %.1f s\n",
                   static_cast<unsigned long long>(result.steps), static_cast<unsigned long long>(max_steps), envs_done,
                   env.num_envs(), std::chrono::duration<double>(now - start).count());
    }
  }
  timeseries.stream() << text;
  resolved.stream() << "# Resolved by `recoil rollout` from " << scenario.file << ": every value, defaults included.\n"
                    << toml::toml_formatter(resolved_scenario(env), toml::toml_formatter::default_flags |
                                                                          toml::format_flags::relaxed_float_precision)
                    << "\n";

  ReplayOutputs replay;
  if (options.replay_page || options.mcap) {
    if (keep_tracks == 0) {
      result.replay_note = "no replay: one episode has " + std::to_string(scenario.timing.episode_steps) +
                           " steps, over the " + std::to_string(kReplayMaxSamples) + " samples a replay holds";
    } else {
      ReplayData data;
      data.title = scenario.name;
      data.command = "recoil rollout " + scenario.file;
      data.dt_s = scenario.timing.policy_dt_s;
      data.arm_length_m = scenario.airframe.arm_length_m;
      data.airframes = {replay_airframe(scenario.airframe)};
      data.max_error_m = scenario.reward.max_error_m;
      data.policies = {std::filesystem::path(scenario.policy.name_or_path).stem().string()};
      data.episodes_in_run = tracks_in_run;
      for (uint64_t t = 0; t < keep_tracks; ++t) {
        const uint32_t e = static_cast<uint32_t>(t % env.num_envs()), episode = static_cast<uint32_t>(t / env.num_envs());
        data.episodes.push_back("env " + std::to_string(e) + (episodes > 1 ? " episode " + std::to_string(episode) : ""));
        ReplayTrack track;
        track.episode = static_cast<uint32_t>(t);
        track.rows = std::move(kept[t]);
        for (const EpisodeSummary& s : result.episodes)
          if (s.env == e && s.episode == episode) {
            track.lost = s.end == EpisodeEnd::crashed;
            track.diverged = s.end == EpisodeEnd::diverged;
          }
        data.tracks.push_back(std::move(track));
      }
      result.replay_note = replay_decimation_note(data);
      replay = write_replay_outputs(data, out_dir, options.replay_page, options.mcap);
    }
  }
  for (uint32_t e = 0; e < flight.size(); ++e) write_flight_log(e, "");
  timeseries.commit();
  resolved.commit();
  replay.commit();
  if (ulog) ulog->commit();
  write_provenance(out_dir, {{"", plugins_in_use(env)}});
  write_data_dictionary(out_dir, {"timeseries.csv"}, env.rotor_count());
  return result;
}

}  // namespace recoil
