#include "recoil/core/rollout.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "recoil/core/output_file.hpp"

namespace recoil {

const char* const kTimeseriesColumns =
    "env,episode,step,t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,u_thrust,u_wx,u_wy,trigger,fd_x,fd_y,fd_z,"
    "rotor_1,rotor_2,rotor_3,rotor_4";

namespace {
constexpr size_t kPreColumns = 18;  // t .. trigger
}

TimeseriesRecorder::TimeseriesRecorder(const VecEnv& env)
    : recording_(env.num_envs(), 0), rows_(kPreColumns * env.num_envs()), episode_(env.num_envs()), step_(env.num_envs()) {}

void TimeseriesRecorder::before_step(const VecEnv& env, uint32_t episodes_to_record) {
  const EnvBuffers& b = env.buffers();
  const ActionParams& act = env.scenario().action;
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    recording_[e] = b.episode_index[e] < episodes_to_record;
    if (!recording_[e]) continue;
    episode_[e] = b.episode_index[e];
    step_[e] = b.step_in_episode[e];
    double* row = &rows_[kPreColumns * e];
    row[0] = b.time_s[e];
    for (int k = 0; k < 3; ++k) row[1 + k] = b.position_m[3 * e + k];
    for (int k = 0; k < 3; ++k) row[4 + k] = b.velocity_m_s[3 * e + k];
    for (int k = 0; k < 4; ++k) row[7 + k] = b.attitude_wxyz[4 * e + k];
    for (int k = 0; k < 3; ++k) row[11 + k] = b.body_rate_rad_s[3 * e + k];
    const float* a = &b.action[3 * e];
    row[14] = std::clamp(a[0], -1.f, 1.f) * act.max_collective_thrust_n;
    row[15] = std::clamp(a[1], -1.f, 1.f) * act.max_body_rate_rad_s;
    row[16] = std::clamp(a[2], -1.f, 1.f) * act.max_body_rate_rad_s;
    row[17] = b.trigger[e];
  }
}

void TimeseriesRecorder::after_step(const VecEnv& env, std::string& out) {
  const EnvBuffers& b = env.buffers();
  for (uint32_t e = 0; e < env.num_envs(); ++e) {
    if (!recording_[e]) continue;
    out += std::to_string(e);
    out += ',';
    out += std::to_string(episode_[e]);
    out += ',';
    out += std::to_string(step_[e]);
    const double* row = &rows_[kPreColumns * e];
    for (size_t k = 0; k < kPreColumns; ++k) {
      out += ',';
      append_number(out, row[k]);
    }
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_number(out, b.step_force_body_n[3 * e + k]);
    }
    for (int k = 0; k < 4; ++k) {
      out += ',';
      append_number(out, b.step_rotor_speed_rad_s[4 * e + k]);
    }
    out += '\n';
  }
}

toml::table resolved_scenario(VecEnv& env) {
  toml::table resolved = env.scenario().resolved;
  for (auto kind : {RECOIL_KIND_DISTURBANCE, RECOIL_KIND_TRIGGER, RECOIL_KIND_CONTROLLER, RECOIL_KIND_POLICY}) {
    PluginInstance* plugin = env.plugin(kind);
    if (!plugin) continue;
    if (toml::table* slot = resolved[kind_name(kind)].as_table()) slot->insert_or_assign("config", plugin->config().resolved);
  }
  return resolved;
}

void check_rollout_output_fits(const Scenario& scenario, const std::string& out_dir) {
  const uint64_t rows = static_cast<uint64_t>(scenario.num_envs) * scenario.episodes * scenario.timing.episode_steps;
  const uint64_t estimate = rows * kTimeseriesBytesPerRow;
  const uint64_t free = free_bytes_at(out_dir);
  if (estimate > free) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%s/timeseries.csv: up to %llu rows (envs × episodes × episode_steps), about %.1f GB, but only %.1f GB "
                  "are free there",
                  out_dir.c_str(), static_cast<unsigned long long>(rows), estimate / 1e9, free / 1e9);
    throw std::runtime_error(text);
  }
}

RolloutResult run_rollout(const Scenario& scenario, PluginRegistry& registry, const std::string& out_dir,
                          bool progress) {
  check_rollout_output_fits(scenario, out_dir);  // before minutes of work, not when the disk is full
  VecEnv env(scenario, registry, /*load_policy=*/true);
  std::filesystem::create_directories(out_dir);
  OutputFile timeseries(out_dir + "/timeseries.csv");
  OutputFile resolved(out_dir + "/scenario.toml");

  RolloutResult result;
  TimeseriesRecorder recorder(env);
  std::string text = std::string(kTimeseriesColumns) + "\n";
  const uint32_t episodes = scenario.episodes;
  const uint64_t max_steps = static_cast<uint64_t>(episodes) * scenario.timing.episode_steps;
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;

  env.reset_all();
  std::vector<uint8_t> done(env.num_envs(), 0);
  uint32_t envs_done = 0;
  while (envs_done < env.num_envs()) {
    env.act();
    recorder.before_step(env, episodes);
    env.step();
    ++result.steps;
    recorder.after_step(env, text);
    if (text.size() > (1u << 22)) {
      timeseries.stream() << text;
      text.clear();
    }
    for (const EpisodeSummary& ended : env.ended_episodes()) {
      if (ended.episode >= episodes) continue;
      result.episodes.push_back(ended);
      if (ended.end == EpisodeEnd::diverged) result.diverged.push_back(ended);
      if (ended.episode + 1 == episodes && !done[ended.env]) {
        done[ended.env] = 1;
        ++envs_done;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (progress && now - last_report > std::chrono::seconds(2)) {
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
  timeseries.commit();
  resolved.commit();
  return result;
}

}  // namespace recoil
