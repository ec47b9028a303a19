#include "recoil/pipeline/replay_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "recoil/core/input_file.hpp"
#include "recoil/pipeline/rollout.hpp"

namespace recoil {

namespace fs = std::filesystem;

namespace {

// Splits one CSV line (no quoting: recoil writes none).
void split(const std::string& line, std::vector<std::string_view>& cells) {
  cells.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.emplace_back(line.data() + start, (comma == std::string::npos ? line.size() : comma) - start);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

double to_double(std::string_view cell, const std::string& where) {
  double v = 0;
  // from_chars reads neither "inf" nor "-nan" the way to_chars writes them everywhere: do it by hand.
  if (cell == "inf") return std::numeric_limits<double>::infinity();
  if (cell == "-inf") return -std::numeric_limits<double>::infinity();
  if (cell == "nan" || cell == "-nan") return std::numeric_limits<double>::quiet_NaN();
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size())
    throw std::runtime_error(where + ": '" + std::string(cell) + "' is not a number");
  return v;
}

}  // namespace

ReplayData replay_from_evaluations(const std::vector<PolicyEvaluation>& runs, const Scenario& scenario,
                                   uint64_t episodes_in_run, const std::string& command) {
  ReplayData data;
  data.title = scenario.name;
  data.command = command;
  data.dt_s = scenario.timing.policy_dt_s;
  data.arm_length_m = scenario.airframe.arm_length_m;
  data.max_error_m = scenario.reward.max_error_m;
  data.episodes_in_run = episodes_in_run;
  size_t kept = 0;
  for (const PolicyEvaluation& run : runs) kept = std::max(kept, run.rows.size());
  for (size_t e = 0; e < kept; ++e) data.episodes.push_back("episode " + std::to_string(e));
  for (size_t p = 0; p < runs.size(); ++p) {
    data.policies.push_back(runs[p].name);
    data.airframes.push_back(replay_airframe(runs[p].airframe));
    for (size_t e = 0; e < runs[p].rows.size(); ++e) {
      ReplayTrack track;
      track.policy = static_cast<uint32_t>(p);
      track.episode = static_cast<uint32_t>(e);
      track.rows = runs[p].rows[e];
      track.lost = e < runs[p].traces.size() && runs[p].traces[e].crashed;
      data.tracks.push_back(std::move(track));
    }
  }
  return data;
}

ReplayData read_run_folder(const std::string& dir, uint64_t max_samples) {
  const fs::path folder(dir);
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw std::runtime_error(dir + ": is a file, not a run folder (give the folder written by `recoil eval`, `run` or "
                                   "`rollout`)");
  if (!fs::is_directory(folder, ec)) throw std::runtime_error(dir + ": no such folder");
  const fs::path csv = folder / "timeseries.csv";
  if (!fs::exists(csv, ec))
    throw std::runtime_error(dir + ": no timeseries.csv (a folder written by `recoil eval`, `run` or `rollout`)");
  check_input_file(csv.string(), "timeseries table", kMaxTimeseriesBytes);

  ReplayData data;
  data.title = folder.lexically_normal().filename().string();
  if (data.title.empty() || data.title == ".") data.title = fs::absolute(folder).lexically_normal().parent_path().filename().string();
  data.command = "recoil replay " + dir;
  std::string policy_plugin = "policy";
  uint64_t episode_steps = 0;
  const fs::path resolved = folder / "scenario.toml";
  if (fs::exists(resolved, ec)) {
    try {
      const toml::table t =
          toml::parse(read_input_file(resolved.string(), "resolved scenario", kMaxScenarioFileBytes), resolved.string());
      data.title = t["scenario"]["name"].value_or(data.title);
      data.dt_s = t["timing"]["policy_dt_s"].value_or(data.dt_s);
      episode_steps = t["timing"]["episode_steps"].value_or<int64_t>(0);
      data.arm_length_m = t["airframe"]["arm_length_m"].value_or(data.arm_length_m);
      data.airframes = {replay_airframe(t, data.arm_length_m)};
      data.max_error_m = t["reward"]["max_error_m"].value_or(data.max_error_m);
      policy_plugin = t["policy"]["plugin"].value_or(policy_plugin);
    } catch (const toml::parse_error& e) {
      throw std::runtime_error(resolved.string() + ": " + std::string(e.description()));
    }
  } else {
    data.max_error_m = 0;  // not known: the page names no bound
  }

  // Pass 1: the header, the tracks and their lengths.
  std::ifstream in = open_input_file(csv.string(), "timeseries table", kMaxTimeseriesBytes);
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::runtime_error(csv.string() + ": empty file, not even a header");
  const bool has_policy = line.rfind("policy,", 0) == 0;
  uint32_t rotor_columns = 0;
  for (uint32_t n = kMinRotors; n <= kMaxRotors; ++n)
    if (line.substr(has_policy ? 7 : 0) == timeseries_columns(n)) rotor_columns = n;
  if (rotor_columns == 0)
    throw std::runtime_error(csv.string() + ": the header is not timeseries.csv's (" + timeseries_columns(0) +
                             ",rotor_1,…,rotor_N)");
  const size_t first = has_policy ? 1 : 0;
  const size_t columns = first + kTimeseriesColumnsBeforeRotors + rotor_columns;

  struct Key {
    std::string policy;
    uint32_t env, episode;
    bool operator<(const Key& o) const { return std::tie(policy, env, episode) < std::tie(o.policy, o.env, o.episode); }
  };
  std::map<Key, uint64_t> lengths;
  std::vector<std::string> policy_order;
  std::vector<std::string_view> cells;
  uint64_t line_number = 1;
  auto parse_key = [&](const std::string& where) {
    Key key{has_policy ? std::string(cells[0]) : policy_plugin, 0, 0};
    key.env = static_cast<uint32_t>(to_double(cells[first], where));
    key.episode = static_cast<uint32_t>(to_double(cells[first + 1], where));
    return key;
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const std::string where = csv.string() + ":" + std::to_string(line_number);
    split(line, cells);
    if (cells.size() != columns)
      throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " columns, expected " + std::to_string(columns));
    const Key key = parse_key(where);
    if (std::find(policy_order.begin(), policy_order.end(), key.policy) == policy_order.end())
      policy_order.push_back(key.policy);
    ++lengths[key];
  }
  if (lengths.empty()) throw std::runtime_error(csv.string() + ": no rows (an empty run): nothing to replay");

  // Episodes: eval flies episode e in environment e; a rollout's are (env, episode) pairs.
  std::vector<std::pair<uint32_t, uint32_t>> episode_keys;
  uint64_t longest = 0;
  for (const auto& [key, n] : lengths) {
    longest = std::max(longest, n);
    const auto pair = std::make_pair(key.episode, key.env);  // a rollout's first episodes of every env first
    if (std::find(episode_keys.begin(), episode_keys.end(), pair) == episode_keys.end()) episode_keys.push_back(pair);
  }
  std::sort(episode_keys.begin(), episode_keys.end());
  bool several_per_env = false;
  for (const auto& k : episode_keys) several_per_env |= k.first > 0;
  const uint64_t keep = replay_episodes_that_fit(policy_order.size(), episode_keys.size(), longest, max_samples);
  if (keep == 0)
    throw std::runtime_error(csv.string() + ": one episode of each policy holds " +
                             std::to_string(longest * policy_order.size()) + " samples, over the page's " +
                             std::to_string(max_samples));
  episode_keys.resize(keep);
  data.policies = policy_order;
  data.episodes_in_run = lengths.size() / std::max<size_t>(1, policy_order.size());
  for (const auto& [episode, env] : episode_keys)
    data.episodes.push_back(has_policy ? "episode " + std::to_string(env)
                                       : several_per_env ? "env " + std::to_string(env) + " episode " + std::to_string(episode)
                                                         : "env " + std::to_string(env));

  // Lost: episodes.csv says so (eval); else an episode shorter than the time limit, or than the longest one.
  std::map<std::pair<std::string, uint32_t>, bool> crashed;
  const fs::path episodes_csv = folder / "episodes.csv";
  if (has_policy && fs::exists(episodes_csv, ec)) {
    // What it says about lost episodes is what the page marks: a file that
    // cannot be read is refused, not passed over (the marks would be lost).
    std::ifstream e = open_input_file(episodes_csv.string(), "episode table", kMaxRunTableBytes);
    std::string header;
    std::getline(e, header);
    split(header, cells);
    // "lost"; folders written before the column was renamed say "crashed".
    auto crashed_column = std::find(cells.begin(), cells.end(), "lost") - cells.begin();
    if (static_cast<size_t>(crashed_column) == cells.size())
      crashed_column = std::find(cells.begin(), cells.end(), "crashed") - cells.begin();
    if (cells.size() < 2 || cells[0] != "policy" || cells[1] != "episode" ||
        static_cast<size_t>(crashed_column) == cells.size())
      throw std::runtime_error(episodes_csv.string() +
                               ":1: the header is not episodes.csv's (policy,episode,...,lost,...): remove the file to "
                               "replay without it");
    const size_t header_cells = cells.size();
    uint64_t n = 1;
    while (std::getline(e, line)) {
      ++n;
      if (line.empty()) continue;
      split(line, cells);
      const std::string where = episodes_csv.string() + ":" + std::to_string(n);
      if (cells.size() != header_cells)
        throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " columns, expected " +
                                 std::to_string(header_cells));
      crashed[{std::string(cells[0]), static_cast<uint32_t>(to_double(cells[1], where))}] =
          to_double(cells[crashed_column], where) != 0;
    }
  }

  // Pass 2: the rows of the episodes kept.
  std::map<Key, size_t> track_of;
  for (const auto& [key, n] : lengths) {
    const auto pair = std::make_pair(key.episode, key.env);
    const auto it = std::find(episode_keys.begin(), episode_keys.end(), pair);
    if (it == episode_keys.end()) continue;
    ReplayTrack track;
    track.policy = static_cast<uint32_t>(std::find(policy_order.begin(), policy_order.end(), key.policy) - policy_order.begin());
    track.episode = static_cast<uint32_t>(it - episode_keys.begin());
    track.rows.reserve(n);
    if (has_policy && crashed.count({key.policy, key.env}))
      track.lost = crashed[{key.policy, key.env}];
    else
      track.lost = n < (episode_steps ? episode_steps : longest);
    track_of[key] = data.tracks.size();
    data.tracks.push_back(std::move(track));
  }
  in.clear();
  in.seekg(0);
  std::getline(in, line);
  line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    const std::string where = csv.string() + ":" + std::to_string(line_number);
    split(line, cells);
    const auto it = track_of.find(parse_key(where));
    if (it == track_of.end()) continue;
    TimeseriesRow r;
    r.env = static_cast<uint32_t>(to_double(cells[first], where));
    r.episode = static_cast<uint32_t>(to_double(cells[first + 1], where));
    r.step = static_cast<uint32_t>(to_double(cells[first + 2], where));
    double* fields[] = {&r.t_s,
                        &r.position_m[0], &r.position_m[1], &r.position_m[2],
                        &r.velocity_m_s[0], &r.velocity_m_s[1], &r.velocity_m_s[2],
                        &r.attitude_wxyz[0], &r.attitude_wxyz[1], &r.attitude_wxyz[2], &r.attitude_wxyz[3],
                        &r.body_rate_rad_s[0], &r.body_rate_rad_s[1], &r.body_rate_rad_s[2],
                        &r.thrust_cmd_n, &r.body_rate_cmd_rad_s[0], &r.body_rate_cmd_rad_s[1], &r.trigger,
                        &r.force_body_n[0], &r.force_body_n[1], &r.force_body_n[2]};
    for (size_t k = 0; k < std::size(fields); ++k) *fields[k] = to_double(cells[first + 3 + k], where);
    // An airframe of fewer rotors than the file's columns (eval) leaves the rest empty.
    for (size_t k = first + kTimeseriesColumnsBeforeRotors; k < columns && !cells[k].empty(); ++k)
      r.rotor_speed_rad_s.push_back(to_double(cells[k], where));
    data.tracks[it->second].rows.push_back(r);
  }
  // A position that is not finite cannot be drawn: the track ends before it,
  // and the page is made with a warning naming the episode and the row.
  for (const auto& [key, index] : track_of) {
    ReplayTrack& track = data.tracks[index];
    for (size_t k = 0; k < track.rows.size(); ++k) {
      const auto& p = track.rows[k].position_m;
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) continue;
      data.warnings.push_back(csv.string() + ": " + (has_policy ? "policy " + key.policy + " " : std::string()) +
                              data.episodes[track.episode] + ": position not finite from step " +
                              std::to_string(track.rows[k].step) + " (" + std::to_string(track.rows.size() - k) +
                              " of its " + std::to_string(track.rows.size()) +
                              " rows); the page draws the episode up to the step before");
      track.rows.resize(k);
      track.lost = true;
      break;
    }
  }
  if (!fs::is_regular_file(resolved)) {
    // No scenario.toml (an eval folder): the step from the rows.
    for (const ReplayTrack& t : data.tracks)
      if (t.rows.size() > 1) {
        data.dt_s = t.rows[1].t_s - t.rows[0].t_s;
        break;
      }
  }
  return data;
}

}  // namespace recoil
