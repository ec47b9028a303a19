#include "recoil/core/replay.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <boost/dll/runtime_symbol_info.hpp>

#include "recoil/core/input_file.hpp"
#include "recoil/core/json_writer.hpp"
#include "recoil/mixer.hpp"

namespace recoil {

namespace fs = std::filesystem;

// The page reads the samples with typed arrays, which are little-endian on every browser's platform.
static_assert(std::endian::native == std::endian::little, "replay.html stores little-endian samples");

namespace {

// The page's files, written by tools/web at build time.
const char* const kAssetFiles[] = {"replay.html", "replay.js", "replay.css"};

std::string read_text(const fs::path& path) {
  return read_input_file(path.string(), "replay page asset", kMaxRunTableBytes);
}

std::string base64(const void* data, size_t size) {
  static const char* const alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    for (int k = 3; k >= 0; --k) out += alphabet[(v >> (6 * k)) & 63];
  }
  if (i + 1 == size) {
    const uint32_t v = bytes[i] << 16;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == size) {
    const uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// The template with each marker replaced, markers looked up in the template
// only (never in what was put in for an earlier one).
std::string fill_template(const std::string& text, std::vector<std::pair<std::string, std::string>> parts) {
  std::vector<std::pair<size_t, size_t>> at;  // (position, part)
  for (size_t i = 0; i < parts.size(); ++i) {
    const size_t pos = text.find(parts[i].first);
    if (pos == std::string::npos) throw std::runtime_error("replay.html: the template has no " + parts[i].first);
    at.emplace_back(pos, i);
  }
  std::sort(at.begin(), at.end());
  std::string out;
  size_t from = 0;
  for (const auto& [pos, i] : at) {
    out.append(text, from, pos - from);
    out += parts[i].second;
    from = pos + parts[i].first.size();
  }
  out.append(text, from, std::string::npos);
  return out;
}

// Inlined scripts and styles must not close their element ("</script") nor
// open an HTML comment ("<!--"), which changes how the rest is parsed.
std::string escape_inline(std::string text, const std::string& tag) {
  for (const std::string& needle : {"</" + tag, std::string("<!--")})
    for (size_t at = 0; (at = text.find(needle, at)) != std::string::npos; at += 2) text.insert(at + 1, 1, '\\');
  return text;
}

// The quantities the aux stream of the page holds, as int16 × a per-page scale:
// these, then rotor_1..rotor_N (N: replay_rotor_channels; NaN past a row's own rotors).
const char* const kAuxNames[] = {"u_thrust", "u_wx", "u_wy", "trigger", "fd_x", "fd_y", "fd_z"};
constexpr size_t kAuxBeforeRotors = std::size(kAuxNames);
std::vector<double> aux_values(const TimeseriesRow& r, uint32_t rotors) {
  std::vector<double> v = {r.thrust_cmd_n,    r.body_rate_cmd_rad_s[0], r.body_rate_cmd_rad_s[1], r.trigger,
                           r.force_body_n[0], r.force_body_n[1],        r.force_body_n[2]};
  for (uint32_t k = 0; k < rotors; ++k)
    v.push_back(k < r.rotor_speed_rad_s.size() ? r.rotor_speed_rad_s[k] : std::numeric_limits<double>::quiet_NaN());
  return v;
}

// A shot is on in a step whose mean disturbance force is over this (the
// recoil is ~1000 N; zero otherwise).
constexpr double kShotForceN = 1.0;

struct TrackMoments {
  int64_t warning = -1, shot = -1, peak = -1;  // row indices; -1: none
  double peak_m = 0;
};

TrackMoments moments(const ReplayTrack& track) {
  TrackMoments m;
  for (size_t k = 0; k < track.rows.size(); ++k) {
    const TimeseriesRow& r = track.rows[k];
    if (m.warning < 0 && r.trigger > 0) m.warning = static_cast<int64_t>(k);
    const double f = std::hypot(r.force_body_n[0], r.force_body_n[1], r.force_body_n[2]);
    if (m.shot < 0 && f > kShotForceN) m.shot = static_cast<int64_t>(k);
  }
  for (size_t k = static_cast<size_t>(std::max<int64_t>(m.shot, 0)); k < track.rows.size(); ++k) {
    const auto& p = track.rows[k].position_m;
    const double d = std::hypot(p[0], p[1], p[2]);
    if (std::isfinite(d) && (m.peak < 0 || d > m.peak_m)) {
      m.peak = static_cast<int64_t>(k);
      m.peak_m = d;
    }
  }
  return m;
}

}  // namespace

uint64_t replay_episodes_that_fit(uint64_t policies, uint64_t episodes, uint64_t steps_per_episode,
                                  uint64_t max_samples) {
  const uint64_t per_episode = std::max<uint64_t>(1, policies) * std::max<uint64_t>(1, steps_per_episode);
  return std::min(episodes, max_samples / per_episode);
}

std::string replay_decimation_note(const ReplayData& data) {
  if (data.episodes.size() >= data.episodes_in_run) return "";
  std::ostringstream s;
  s << "shows the first " << data.episodes.size() << " of " << data.episodes_in_run << " episodes of each policy (a page holds at most "
    << kReplayMaxSamples << " samples; every episode is in timeseries.csv, and `recoil replay` "
    << "makes a page from it)";
  return s.str();
}

std::string replay_asset_dir() {
  const fs::path prefix = fs::path(boost::dll::program_location().string()).parent_path().parent_path();
  return (prefix / RECOIL_INSTALL_REPLAY_RELDIR).lexically_normal().string();
}

void check_replay_assets() {
  const fs::path dir = replay_asset_dir();
  for (const char* name : kAssetFiles)
    if (!fs::is_regular_file(dir / name))
      throw std::runtime_error("the replay page's files are missing: no " + (dir / name).string() +
                               " (they are built from tools/web after `npm ci` there: run tools/bootstrap.sh)");
}

std::string replay_page(const ReplayData& data) {
  if (data.tracks.empty()) throw std::runtime_error("replay: no episode to show");
  check_replay_assets();
  const fs::path dir = replay_asset_dir();

  // Every aux channel is stored as int16 × scale, the scale from its largest value.
  const uint32_t rotors = replay_rotor_channels(data);
  const size_t kAuxChannels = kAuxBeforeRotors + rotors;
  std::vector<double> scale(kAuxChannels, 0.0);
  for (const ReplayTrack& track : data.tracks)
    for (const TimeseriesRow& row : track.rows) {
      const auto v = aux_values(row, rotors);
      for (size_t c = 0; c < kAuxChannels; ++c)
        if (std::isfinite(v[c])) scale[c] = std::max(scale[c], std::abs(v[c]));
    }
  for (double& s : scale) s = s > 0 ? s / 32767.0 : 1.0;

  std::string json = "{\"format\":1,\"title\":";
  append_json_string(json, data.title);
  json += ",\"command\":";
  append_json_string(json, data.command);
  json += ",\"dt_s\":";
  append_json_number(json, data.dt_s);
  json += ",\"arm_length_m\":";
  append_json_number(json, data.arm_length_m);
  append_airframes_json(json, data);
  json += ",\"max_error_m\":";
  append_json_number(json, data.max_error_m);
  json += ",\"episodes_in_run\":" + std::to_string(data.episodes_in_run);
  json += ",\"note\":";
  append_json_string(json, replay_decimation_note(data));
  json += ",\"policies\":[";
  for (size_t i = 0; i < data.policies.size(); ++i) {
    if (i) json += ',';
    append_json_string(json, data.policies[i]);
  }
  json += "],\"episodes\":[";
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    if (i) json += ',';
    append_json_string(json, data.episodes[i]);
  }
  json += "],\"aux_channels\":[";
  for (size_t c = 0; c < kAuxChannels; ++c)
    json += std::string(c ? ",\"" : "\"") +
            (c < kAuxBeforeRotors ? std::string(kAuxNames[c]) : "rotor_" + std::to_string(c - kAuxBeforeRotors + 1)) +
            "\"";
  json += "],\"aux_scale\":[";
  for (size_t c = 0; c < kAuxChannels; ++c) {
    if (c) json += ',';
    append_json_number(json, scale[c]);
  }
  json += "],\"tracks\":[";
  std::vector<float> pose;
  std::vector<int16_t> aux;
  for (size_t i = 0; i < data.tracks.size(); ++i) {
    const ReplayTrack& track = data.tracks[i];
    const TrackMoments m = moments(track);
    pose.clear();
    aux.clear();
    for (const TimeseriesRow& row : track.rows) {
      for (double v : row.position_m) pose.push_back(static_cast<float>(v));
      for (double v : row.attitude_wxyz) pose.push_back(static_cast<float>(v));
      const auto v = aux_values(row, rotors);
      for (size_t c = 0; c < kAuxChannels; ++c) {
        const double q = std::isfinite(v[c]) ? std::round(v[c] / scale[c]) : 0.0;
        aux.push_back(static_cast<int16_t>(std::clamp(q, -32767.0, 32767.0)));
      }
    }
    if (i) json += ',';
    json += "{\"policy\":" + std::to_string(track.policy) + ",\"episode\":" + std::to_string(track.episode) +
            ",\"n\":" + std::to_string(track.rows.size()) + ",\"t0_s\":";
    append_json_number(json, track.rows.empty() ? 0.0 : track.rows.front().t_s);
    json += std::string(",\"lost\":") + (track.lost || track.diverged ? "true" : "false");
    json += std::string(",\"diverged\":") + (track.diverged ? "true" : "false");
    json += ",\"warning\":" + std::to_string(m.warning) + ",\"shot\":" + std::to_string(m.shot) +
            ",\"peak\":" + std::to_string(m.peak) + ",\"peak_m\":";
    append_json_number(json, m.peak_m);
    json += ",\"pose\":\"" + base64(pose.data(), pose.size() * sizeof(float)) + "\"";
    json += ",\"aux\":\"" + base64(aux.data(), aux.size() * sizeof(int16_t)) + "\"}";
  }
  json += "]}";

  std::string title = data.title;
  for (char& c : title)
    if (c == '<' || c == '>' || c == '&') c = ' ';
  return fill_template(read_text(dir / "replay.html"),
                       {{"@RECOIL_TITLE@", title},
                        {"/*@RECOIL_STYLE@*/", escape_inline(read_text(dir / "replay.css"), "style")},
                        {"@RECOIL_DATA@", json},
                        {"/*@RECOIL_SCRIPT@*/", escape_inline(read_text(dir / "replay.js"), "script")}});
}

void ReplayOutputs::commit() {
  if (page) page->commit();
  if (recording) recording->commit();
}

ReplayOutputs write_replay_outputs(const ReplayData& data, const std::string& dir, bool page, bool mcap) {
  ReplayOutputs outputs;
  if (page) {
    outputs.page = std::make_unique<OutputFile>(dir + "/replay.html");
    outputs.page->stream() << replay_page(data);
  }
  if (mcap) {
    outputs.recording = std::make_unique<OutputFile>(dir + "/episodes.mcap");
    write_episodes_mcap(data, *outputs.recording);
  }
  return outputs;
}

}  // namespace recoil
