// The world (the drone and its cannon) apart from the protocol: which keys
// belong to it, a world file read and merged into a scenario document, and
// the world of a resolved scenario as a patch another protocol flies.
#include <array>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/resolved_scenario.hpp"
#include "recoil//core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"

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

std::string world_keys_text() {
  std::string text;
  for (const char* s : kWorldSections) text += std::string(text.empty() ? "[" : ", [") + s + "]";
  for (const auto& k : kWorldKeys) text += std::string(", ") + k.section + "." + k.key;
  return text;
}

// Every world key the document holds: whole sections, and the single keys.
std::vector<std::string> world_keys_in(const toml::table& document) {
  std::vector<std::string> keys;
  for (const char* s : kWorldSections)
    if (document.contains(s)) keys.emplace_back(s);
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
}

// A world file read: only world keys (ScenarioError otherwise, naming file:line).
toml::table read_world_file(const std::string& path, const std::string& named_at) {
  std::string text;
  try {
    text = read_input_file(path, "world file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({named_at + ": " + e.what()});
  }
  toml::table world;
  try {
    world = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw ScenarioError({path + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description())});
  }
  std::vector<std::string> problems;
  for (const auto& [key, node] : world) {
    const std::string section(key.str());
    if (is_world_key(section)) continue;
    const toml::table* table = node.as_table();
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
  const toml::table resolved = resolved_with_plugin_configs(scenario);
  toml::table world;
  for (const char* s : kWorldSections)
    if (const toml::node* node = resolved.get(s)) world.insert_or_assign(s, *node);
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
  const fs::path given(named->as_string()->get());
  const std::string path =
      given.is_absolute() ? given.string() : (fs::path(file).parent_path() / given).lexically_normal().string();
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
  toml::table document;
  try {
    document = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ScenarioError({file + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description())});
  }
  merge_own_world(document, file);
  return document;
}

}  // namespace recoil
