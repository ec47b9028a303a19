// The rotor layouts a replay draws (replay.hpp: ReplayAirframe).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "recoil/core/number_text.hpp"
#include "recoil/core/replay.hpp"

namespace recoil {

ReplayAirframe replay_airframe(const AirframeParams& airframe) {
  return {airframe.rotor_position_m, airframe.rotor_spin};
}

ReplayAirframe replay_airframe(uint32_t rotor_count, double arm_length_m) {
  ReplayAirframe a;
  if (rotor_count == 4 || rotor_count == 6) {
    named_rotor_layout(rotor_count == 4 ? "quad_x" : "hex_x", arm_length_m, a.rotor_position_m, a.rotor_spin);
    return a;
  }
  for (uint32_t k = 0; k < rotor_count; ++k) {
    const double angle = 2 * std::numbers::pi * k / rotor_count;
    a.rotor_position_m.insert(a.rotor_position_m.end(),
                              {arm_length_m * std::cos(angle), arm_length_m * std::sin(angle), 0.0});
    a.rotor_spin.push_back(k % 2 == 0 ? 1 : -1);
  }
  return a;
}

// The rotors of a resolved scenario's [airframe]: a layout name or a list of
// { position_m, spin }; an empty airframe (the rows' count decides) otherwise.
ReplayAirframe replay_airframe(const toml::table& scenario, double arm_length_m) {
  ReplayAirframe a;
  const auto rotors = scenario["airframe"]["rotors"];
  if (const auto name = rotors.value<std::string>()) {
    if (!named_rotor_layout(*name, arm_length_m, a.rotor_position_m, a.rotor_spin)) return {};
  } else if (const toml::array* list = rotors.as_array()) {
    for (const toml::node& item : *list) {
      const toml::array* p = item.as_table() ? (*item.as_table())["position_m"].as_array() : nullptr;
      if (!p || p->size() != 3) return {};
      for (const toml::node& x : *p) a.rotor_position_m.push_back(x.value_or(0.0));
      a.rotor_spin.push_back((*item.as_table())["spin"].value_or(1.0));
    }
  }
  return a;
}

ReplayAirframe airframe_of_policy(const ReplayData& data, uint32_t policy) {
  if (policy < data.airframes.size() && data.airframes[policy].rotor_count() > 0) return data.airframes[policy];
  uint32_t rotors = 0;
  for (const ReplayTrack& track : data.tracks)
    if (track.policy == policy && !track.rows.empty())
      rotors = std::max(rotors, static_cast<uint32_t>(track.rows.front().rotor_speed_rad_s.size()));
  return replay_airframe(rotors ? rotors : 4, data.arm_length_m);
}

uint32_t replay_rotor_channels(const ReplayData& data) {
  size_t rotors = 0;
  for (const ReplayTrack& track : data.tracks)
    for (const TimeseriesRow& row : track.rows) rotors = std::max(rotors, row.rotor_speed_rad_s.size());
  return static_cast<uint32_t>(rotors);
}

void append_airframes_json(std::string& json, const ReplayData& data) {
  json += ",\"airframes\":[";
  for (uint32_t p = 0; p < data.policies.size(); ++p) {
    const ReplayAirframe a = airframe_of_policy(data, p);
    json += p ? ",{\"rotors\":[" : "{\"rotors\":[";
    for (uint32_t r = 0; r < a.rotor_count(); ++r) {
      json += r ? ",[" : "[";
      for (int k = 0; k < 3; ++k) {
        append_number(json, a.rotor_position_m[3 * r + k]);
        json += ',';
      }
      append_number(json, a.rotor_spin[r]);
      json += ']';
    }
    json += "]}";
  }
  json += ']';
}

}  // namespace recoil
