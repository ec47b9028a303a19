// The world (the drone and its cannon) apart from the protocol: which keys
// belong to it, a world file read and merged into a scenario document, and
// the world of a resolved scenario as a patch another protocol flies.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"
#include "world_merge.hpp"

namespace recoil {

namespace fs = std::filesystem;

namespace {

// Sections that belong to the world as a whole, and single keys of protocol sections.
constexpr std::array<const char*, 6> kWorldSections = {"airframe", "disturbance", "trigger", "controller", "action",
                                                       "payload"};
struct WorldKey {
  const char* section;
  const char* key;
};
constexpr std::array<WorldKey, 4> kWorldKeys = {{{"timing", "policy_dt_s"},
                                                 {"timing", "physics_substeps"},
                                                 {"observation", "history_steps"},
                                                 {"shot", "lead_time_s"}}};

// Keys of world sections that belong to the protocol: a fault it flies, not the drone.
constexpr std::array<WorldKey, 1> kProtocolKeysOfWorldSections = {{{"action", "latency_steps"}}};

bool is_protocol_key_of_world_section(const std::string& section, const std::string& key) {
  for (const auto& k : kProtocolKeysOfWorldSections)
    if (section == k.section && key == k.key) return true;
  return false;
}

std::string world_keys_text() {
  std::string text;
  for (const char* s : kWorldSections) text += std::string(text.empty() ? "[" : ", [") + s + "]";
  for (const auto& k : kWorldKeys) text += std::string(", ") + k.section + "." + k.key;
  return text;
}

// Every world key the document holds: whole sections, and the single keys.
std::vector<std::string> world_keys_in(const toml::table& document) {
  std::vector<std::string> keys;
  for (const char* s : kWorldSections) {
    const toml::table* section = document[s].as_table();
    bool only_protocol_keys = section != nullptr;
    if (section)
      for (const auto& [key, node] : *section) only_protocol_keys &= is_protocol_key_of_world_section(s, std::string(key.str()));
    if (document.contains(s) && !only_protocol_keys) keys.emplace_back(s);
  }
  for (const auto& k : kWorldKeys)
    if (const toml::table* t = document[k.section].as_table(); t && t->contains(k.key))
      keys.push_back(std::string(k.section) + "." + k.key);
  return keys;
}

const toml::node* node_at(const toml::table& document, const std::string& dotted) {
  const auto dot = dotted.find('.');
  if (dot == std::string::npos) return document.get(dotted);
  const toml::table* t = document[dotted.substr(0, dot)].as_table();
  return t ? t->get(dotted.substr(dot + 1)) : nullptr;
}

// The world's values moved (sources kept) or copied into the document, the document's own removed first.
void replace_world(toml::table& document, toml::table&& world) {
  std::vector<std::pair<WorldKey, toml::table>> kept;  // the protocol's keys of world sections
  for (const auto& k : kProtocolKeysOfWorldSections)
    if (const toml::table* section = document[k.section].as_table(); section && section->contains(k.key))
      kept.push_back({k, toml::table{{"v", *section->get(k.key)}}});
  for (const char* s : kWorldSections) document.erase(s);
  for (const auto& k : kWorldKeys)
    if (toml::table* t = document[k.section].as_table()) t->erase(k.key);
  for (const char* s : kWorldSections)
    if (toml::node* node = world.get(s)) document.insert_or_assign(s, std::move(*node));
  for (const auto& k : kWorldKeys) {
    toml::table* from = world[k.section].as_table();
    toml::node* node = from ? from->get(k.key) : nullptr;
    if (!node) continue;
    if (!document[k.section].as_table()) document.insert_or_assign(k.section, toml::table{});
    document[k.section].as_table()->insert_or_assign(k.key, std::move(*node));
  }
  for (auto& [k, holder] : kept) {
    if (!document[k.section].as_table()) document.insert_or_assign(k.section, toml::table{});
    document[k.section].as_table()->insert_or_assign(k.key, std::move(*holder.get("v")));
  }
}

// A world file read: only world keys (ScenarioError otherwise, naming file:line).
toml::table read_world_file(const std::string& path, const std::string& named_at) {
  std::string text;
  try {
    text = read_input_file(path, "world file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({named_at + ": " + e.what()});
  }
  toml::table world = parse_toml_document(text, path);
  std::vector<std::string> problems;
  for (const auto& [key, node] : world) {
    const std::string section(key.str());
    const toml::table* table = node.as_table();
    if (is_world_key(section)) {
      if (table)
        for (const auto& [sub, value] : *table)
          if (is_protocol_key_of_world_section(section, std::string(sub.str())))
            problems.push_back(node_location(path, value) + ": " + section + "." + std::string(sub.str()) +
                               ": a protocol key (a fault the protocol flies), not the drone's; set it in the scenario");
      continue;
    }
    bool any_world_key = false;
    for (const auto& k : kWorldKeys) any_world_key |= section == k.section;
    if (!table || !any_world_key) {
      problems.push_back(node_location(path, node) + ": " + section + ": not a world key; a world file holds only " +
                         world_keys_text() + " (the rest is the protocol's, in the scenario)");
      continue;
    }
    for (const auto& [sub, value] : *table)
      if (!is_world_key(section + "." + std::string(sub.str())))
        problems.push_back(node_location(path, value) + ": " + section + "." + std::string(sub.str()) +
                           ": not a world key; a world file holds only " + world_keys_text() +
                           " (the rest is the protocol's, in the scenario)");
  }
  if (!problems.empty()) throw ScenarioError(problems);
  return world;
}

std::string marker_of(const toml::table& document) {
  const toml::table* marker = document["world"].as_table();
  const auto from = marker ? (*marker)["merged_from"].value<std::string>() : std::nullopt;
  return from ? *from : "";
}

void set_marker(toml::table& document, const std::string& world) {
  document.insert_or_assign("world", toml::table{{"merged_from", world}});
}

}  // namespace

bool is_world_key(const std::string& dotted_key) {
  for (const auto& k : kProtocolKeysOfWorldSections)
    if (dotted_key == std::string(k.section) + "." + k.key) return false;
  for (const char* s : kWorldSections) {
    const std::string section(s);
    if (dotted_key == section || dotted_key.rfind(section + ".", 0) == 0) return true;
  }
  for (const auto& k : kWorldKeys)
    if (dotted_key == std::string(k.section) + "." + k.key) return true;
  return false;
}

toml::table resolved_with_plugin_configs(const Scenario& scenario) {
  toml::table resolved = scenario.resolved;
  auto add_config = [](toml::node* slot, const PluginChoice& choice) {
    if (toml::table* table = slot ? slot->as_table() : nullptr; table && !choice.config.empty())
      table->insert_or_assign("config", choice.config);
  };
  if (toml::array* entries = resolved["disturbance"].as_array())
    for (size_t i = 0; i < entries->size() && i < scenario.disturbances.size(); ++i)
      add_config(entries->get(i), scenario.disturbances[i]);
  else if (!scenario.disturbances.empty())
    add_config(resolved.get("disturbance"), scenario.disturbances[0]);
  add_config(resolved.get("trigger"), scenario.trigger);
  add_config(resolved.get("controller"), scenario.controller);
  add_config(resolved.get("policy"), scenario.policy);
  return resolved;
}

toml::table world_of(const Scenario& scenario) {
  const toml::table resolved = scenario.world_alone.empty() ? resolved_with_plugin_configs(scenario) : scenario.world_alone;
  toml::table world;
  for (const char* s : kWorldSections)
    if (const toml::node* node = resolved.get(s)) world.insert_or_assign(s, *node);
  for (const auto& k : kProtocolKeysOfWorldSections)
    if (toml::table* section = world[k.section].as_table()) section->erase(k.key);
  for (const auto& k : kWorldKeys)
    if (const toml::node* node = node_at(resolved, std::string(k.section) + "." + k.key)) {
      if (!world[k.section].as_table()) world.insert_or_assign(k.section, toml::table{});
      world[k.section].as_table()->insert_or_assign(k.key, *node);
    }
  return world;
}

ScenarioPatch world_patch(const Scenario& scenario, const std::string& origin) {
  ScenarioPatch patch;
  patch.key = "world";
  patch.holder.insert_or_assign("v", world_of(scenario));
  patch.origin = origin;
  patch.given = "world=(" + origin + ")";
  return patch;
}

std::string world_override(const std::string& world_file) {
  std::ostringstream text;
  text << "world=" << toml::value<std::string>(fs::absolute(world_file).lexically_normal().string());
  return text.str();
}

// The document's own `world = "file"` (relative to the scenario), merged in once.
void merge_own_world(toml::table& document, const std::string& file) {
  const toml::node* named = document.get("world");
  if (!named || document["world"].as_table()) return;  // none, or merged already (the marker)
  const std::string where = node_location(file, *named) + ": world";
  if (!named->is_string())
    throw ScenarioError({where + ": expected the world file's name (world = \"worlds/x.toml\")"});
  const std::string path = resolve_near(fs::path(file).parent_path().string(), named->as_string()->get());
  std::vector<std::string> problems;
  for (const auto& key : world_keys_in(document))
    problems.push_back(node_location(file, *node_at(document, key)) + ": " + key + ": a world key, but the scenario flies the world " +
                       path + " (" + where.substr(0, where.size() - 7) +
                       "); set it in the world file, or override it with --set");
  if (!problems.empty()) throw ScenarioError(problems);
  replace_world(document, read_world_file(path, where));
  set_marker(document, path);
}

// A "world" patch: a world file by name (absolute, or relative to the working folder), or a world table.
void apply_world_patch(toml::table& document, const ScenarioPatch& patch) {
  const toml::node& value = patch.value();
  if (const toml::table* table = value.as_table()) {
    replace_world(document, toml::table(*table));
    set_marker(document, patch.origin);
    return;
  }
  if (!value.is_string())
    throw ScenarioError({patch.origin + " world: expected the world file's name (--world FILE)"});
  const std::string path = fs::path(value.as_string()->get()).lexically_normal().string();
  replace_world(document, read_world_file(path, patch.origin + " world"));
  set_marker(document, path);
}

std::string world_file_of(const toml::table& document) { return marker_of(document); }

toml::table parse_scenario_document(const std::string& text, const std::string& file) {
  toml::table document = parse_toml_document(text, file);
  merge_own_world(document, file);
  return document;
}

}  // namespace recoil

// ---- a protocol's changes to its world (docs/scenarios.md, "A protocol's changes to its world") ----

namespace recoil {

namespace {

// [lo, hi] from a number (lo = hi) or a list of two, each positive, lo <= hi.
std::optional<std::array<double, 2>> scale_range(const toml::node& node, const std::string& where, Diagnostics& diagnostics) {
  std::array<double, 2> range{};
  if (const auto one = node.value<double>(); one && node.is_number()) {
    range = {*one, *one};
  } else if (const toml::array* two = node.as_array(); two && two->size() == 2 && (*two)[0].is_number() &&
                                                       (*two)[1].is_number()) {
    range = {*(*two)[0].value<double>(), *(*two)[1].value<double>()};
  } else {
    diagnostics.error(where + ": expected a scale (1.2) or a range of scales ([0.65, 1.4])");
    return std::nullopt;
  }
  if (!(range[0] > 0 && range[1] >= range[0] && std::isfinite(range[1]))) {
    diagnostics.error(where + ": expected positive scales, the smaller first");
    return std::nullopt;
  }
  return range;
}

double config_number(const toml::table& config, const char* key, const std::string& where, const std::string& need,
                     Diagnostics& diagnostics, bool& ok) {
  const auto value = config[key].value<double>();
  if (!value) {
    diagnostics.error(where + ": the cannon (disturbance.0) sets no " + key + "; " + need);
    ok = false;
    return 0;
  }
  return *value;
}

}  // namespace

void apply_world_set(toml::table& document, const std::string& file, Diagnostics& diagnostics) {
  const toml::node* node = document.get("world_set");
  if (!node) return;
  const toml::array* list = node->as_array();
  if (!list) {
    diagnostics.error(node_location(file, *node) + ": world_set: expected a list of \"key=value\" texts");
    document.erase("world_set");
    return;
  }
  std::vector<ScenarioPatch> patches;
  for (const auto& item : *list) {
    const std::string where = node_location(file, item) + ": world_set";
    if (!item.is_string()) {
      diagnostics.error(where + ": expected \"key=value\" texts");
      continue;
    }
    try {
      ScenarioPatch patch = parse_scenario_patch(item.as_string()->get(), where);
      if (!is_world_key(patch.key) || patch.key == "world")
        diagnostics.error(where + ": " + patch.key + " is not a world key; set it in its own section of the protocol");
      else
        patches.push_back(std::move(patch));
    } catch (const ScenarioError& e) {
      for (const auto& m : e.messages()) diagnostics.error(m);
    }
  }
  document.erase("world_set");
  for (const auto& patch : patches) apply_scenario_patch(document, patch, diagnostics);
}

bool has_protocol_cannon(const toml::table& document) {
  return document.contains("cannon") || document.contains("added_disturbance");
}

namespace {
// The disturbances as a list, the world's cannon first; null if the reader will refuse them.
toml::array* disturbance_list(toml::table& document) {
  if (!document.contains("disturbance")) document.insert_or_assign("disturbance", toml::table{{"plugin", "recoil_impulse"}});
  if (toml::table* one = document["disturbance"].as_table()) {
    toml::array list;
    list.push_back(std::move(*one));
    document.insert_or_assign("disturbance", std::move(list));
  }
  toml::array* entries = document["disturbance"].as_array();
  return entries && !entries->empty() && entries->is_array_of_tables() ? entries : nullptr;
}

// The cannon's (the first disturbance's) config table, made if it has none.
toml::table& cannon_config(toml::array& entries) {
  toml::table& first = *entries.get(0)->as_table();
  if (!first["config"].as_table()) first.insert_or_assign("config", toml::table{});
  return *first["config"].as_table();
}
}  // namespace

void apply_added_disturbances(toml::table& document, const std::string& file, Diagnostics& diagnostics) {
  const toml::node* node = document.get("added_disturbance");
  toml::array* entries = node ? disturbance_list(document) : nullptr;
  if (entries) {
    const toml::array* added = node->as_array();
    if (!added || !added->is_array_of_tables()) {
      diagnostics.error(node_location(file, *node) + ": added_disturbance: expected [[added_disturbance]] tables");
    } else {
      for (const auto& entry : *added) {
        if (!entry.as_table()->contains("plugin"))
          diagnostics.error(node_location(file, entry) + ": added_disturbance: an entry names its plugin (plugin = \"wind\")");
        entries->push_back(entry);
      }
    }
  }
  document.erase("added_disturbance");
}

namespace {

// [cannon] max_recovery_s: the widened cannon's largest shot (its largest
// force for its longest duration) must not need more than this many seconds
// of the airframe's whole thrust reserve to take back: J_max / reserve <=
// max_recovery_s. Above it the longest duration and the largest force are
// both lowered by the same factor (the square root of the impulse's), the
// duration not below the shortest: cutting the duration alone left the
// hexacopter no shot as long as twice its own, and it lost those.
void cap_cannon_recovery(toml::table& config, const AirframeParams& airframe, double max_recovery_s,
                         const std::string& where, Diagnostics& diagnostics) {
  const double reserve_n = airframe.max_thrust_n() - airframe.weight_n();
  const auto f_lo = config["peak_force_min_n"].value<double>(), f_hi = config["peak_force_max_n"].value<double>();
  const auto d_min = config["duration_s"].value<double>();
  if (!f_lo || !f_hi || !d_min) {
    diagnostics.error(where + ": the cannon (disturbance.0) sets no peak_force_min_n, peak_force_max_n and duration_s "
                      "(recoil_impulse); max_recovery_s caps their product");
    return;
  }
  if (reserve_n <= 0) return;  // the airframe's reader has said so
  const double d_max = std::max(*d_min, config["duration_max_s"].value_or(*d_min));
  const double force = std::max(std::abs(*f_lo), std::abs(*f_hi));
  const double impulse_cap_n_s = max_recovery_s * reserve_n;
  if (force * d_max <= impulse_cap_n_s) return;
  const double duration = std::max(*d_min, d_max * std::sqrt(impulse_cap_n_s / (force * d_max)));
  if (duration > *d_min)
    config.insert_or_assign("duration_max_s", duration);
  else
    config.erase("duration_max_s");
  const double capped = impulse_cap_n_s / duration;  // the largest force magnitude left
  auto clamp = [&](double f) { return std::clamp(f, -capped, capped); };
  config.insert_or_assign("peak_force_min_n", clamp(*f_lo));
  config.insert_or_assign("peak_force_max_n", clamp(*f_hi));
}

}  // namespace

std::optional<CannonRecoveryCap> apply_cannon_scales(toml::table& document, const std::string& file,
                                                     Diagnostics& diagnostics) {
  std::optional<CannonRecoveryCap> recovery_cap;
  const toml::node* node = document.get("cannon");
  toml::array* entries = node ? disturbance_list(document) : nullptr;
  if (entries) {
    const toml::table* cannon = node->as_table();
    toml::table& config = cannon_config(*entries);
    if (!cannon) {
      diagnostics.error(node_location(file, *node) + ": cannon: expected a [cannon] table");
    } else {
      for (const auto& [key, value] : *cannon) {
        const std::string k(key.str());
        const std::string where = node_location(file, value) + ": cannon." + k;
        if (k == "force_scale") {
          const auto scale = scale_range(value, where, diagnostics);
          bool ok = scale.has_value();
          const std::string need = "force_scale scales peak_force_min_n and peak_force_max_n (recoil_impulse)";
          const double lo = config_number(config, "peak_force_min_n", where, need, diagnostics, ok);
          const double hi = config_number(config, "peak_force_max_n", where, need, diagnostics, ok);
          if (!ok) continue;
          const double nominal = 0.5 * (lo + hi);  // the middle of the world's range, scaled both ways
          config.insert_or_assign("peak_force_min_n", std::min(nominal * (*scale)[0], nominal * (*scale)[1]));
          config.insert_or_assign("peak_force_max_n", std::max(nominal * (*scale)[0], nominal * (*scale)[1]));
        } else if (k == "duration_scale") {
          const auto scale = scale_range(value, where, diagnostics);
          bool ok = scale.has_value();
          const double duration = config_number(config, "duration_s", where,
                                                "duration_scale scales duration_s (recoil_impulse)", diagnostics, ok);
          if (ok && config["duration_max_s"].value<double>().value_or(0) > 0) {
            diagnostics.error(where + ": the cannon already draws its duration (duration_max_s); scale a fixed one");
            ok = false;
          }
          if (!ok) continue;
          config.insert_or_assign("duration_s", duration * (*scale)[0]);
          if ((*scale)[1] > (*scale)[0]) config.insert_or_assign("duration_max_s", duration * (*scale)[1]);
        } else if (k == "max_recovery_s") {
          // Applied after the scales (below), on the ranges they leave.
          const auto cap = value.value<double>();
          if (!cap || *cap <= 0) diagnostics.error(where + ": expected a number of seconds > 0");
        } else if (k == "config") {
          const toml::table* set = value.as_table();
          if (!set) {
            diagnostics.error(where + ": expected a [cannon.config] table of the cannon plugin's keys");
            continue;
          }
          for (const auto& [sub, v] : *set) config.insert_or_assign(sub, v);
        } else {
          diagnostics.error(where + ": not a key of [cannon] (force_scale, duration_scale, max_recovery_s, [cannon.config])");
        }
      }
      if (const auto cap = (*cannon)["max_recovery_s"].value<double>(); cap && *cap > 0)
        recovery_cap = CannonRecoveryCap{*cap, node_location(file, *cannon->get("max_recovery_s")) +
                                                   ": cannon.max_recovery_s"};
    }
  }
  document.erase("cannon");
  return recovery_cap;
}

void apply_cannon_recovery_cap(toml::table& document, const AirframeParams& airframe, const CannonRecoveryCap& cap,
                               Diagnostics& diagnostics) {
  toml::array* entries = disturbance_list(document);
  if (!entries) return;  // apply_cannon_scales has said so
  cap_cannon_recovery(cannon_config(*entries), airframe, cap.max_recovery_s, cap.where, diagnostics);
}

}  // namespace recoil
