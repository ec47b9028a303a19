// Setting one dotted key of a scenario document (an override), with the
// value labelled by where it came from, and the plugin swap that drops the
// old plugin's file config.
#include <optional>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"
#include "world_merge.hpp"

namespace recoil {

toml::table labelled_value(const toml::node& value, const std::string& origin) {
  // toml++ keeps a node's source only when it is parsed or moved, never when
  // it is copied: parse an empty value of the right type with `origin` as its
  // source, then assign the value, which keeps the source.
  const char* blank = value.is_string()           ? "v = ''"
                      : value.is_integer()        ? "v = 0"
                      : value.is_floating_point() ? "v = 0.0"
                      : value.is_boolean()        ? "v = false"
                      : value.is_array()          ? "v = []"
                      : value.is_table()          ? "v = {}"
                                                  : nullptr;
  toml::table holder;
  if (!blank) {
    holder.insert_or_assign("v", value);  // dates and times: no key takes one, the reader says so
    return holder;
  }
  holder = toml::parse(blank, std::string_view(origin));
  toml::node& v = *holder.get("v");
  if (auto* text = v.as_string()) *text = value.as_string()->get();
  else if (auto* integer = v.as_integer()) *integer = value.as_integer()->get();
  else if (auto* number = v.as_floating_point()) *number = value.as_floating_point()->get();
  else if (auto* flag = v.as_boolean()) *flag = value.as_boolean()->get();
  else if (auto* array = v.as_array()) for (const auto& item : *value.as_array()) array->push_back(item);
  else if (auto* table = v.as_table()) {
    for (const auto& [key, item] : *value.as_table()) table->insert(key, item);
    table->is_inline(value.as_table()->is_inline());  // parsed as "{}", printed as the value was
  }
  return holder;
}

ScenarioPatch scenario_patch(const std::string& key, const toml::node& value, const std::string& origin) {
  ScenarioPatch patch;
  patch.key = key;
  patch.holder.insert_or_assign("v", value);
  patch.origin = origin;
  std::ostringstream given;  // "v = <value>": for reports only, never read back
  given << toml::toml_formatter(toml::table{{"v", value}});
  const std::string line = given.str();
  patch.given = key + "=" + line.substr(line.find('=') + 2);
  return patch;
}

namespace {
// "key=value" → a patch, or a problem in `diagnostics` (nothing returned).
std::optional<ScenarioPatch> read_patch(const std::string& assignment, const std::string& origin,
                                        Diagnostics& diagnostics) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    diagnostics.error(origin + " " + assignment + ": expected key=value");
    return std::nullopt;
  }
  ScenarioPatch patch;
  patch.key = assignment.substr(0, eq);
  patch.origin = origin;
  patch.given = assignment;
  const std::string text = assignment.substr(eq + 1);
  if (text.find_first_of("\r\n") != std::string::npos) {
    // TOML would read the next line as another key and drop it from view.
    diagnostics.error(origin + " " + patch.key + ": the value has a line break; --set sets one key to a one-line value");
    return std::nullopt;
  }
  // The one parse of the value: from here on it is a typed TOML value.
  try {
    patch.holder = toml::parse("v = " + text, std::string_view(origin));
  } catch (const toml::parse_error&) {
    patch.holder.insert_or_assign("v", text);  // bare words are strings
  }
  return patch;
}
}  // namespace

ScenarioPatch parse_scenario_patch(const std::string& assignment, const std::string& origin) {
  Diagnostics diagnostics;
  auto patch = read_patch(assignment, origin, diagnostics);
  diagnostics.throw_if_any();
  return std::move(*patch);
}

std::vector<ScenarioPatch> parse_scenario_patches(const std::vector<std::string>& assignments, const std::string& origin) {
  Diagnostics diagnostics;
  std::vector<ScenarioPatch> patches;
  for (const auto& assignment : assignments)
    if (auto patch = read_patch(assignment, origin, diagnostics)) patches.push_back(std::move(*patch));
  diagnostics.throw_if_any();
  return patches;
}

void apply_scenario_patch(toml::table& document, const ScenarioPatch& patch, Diagnostics& diagnostics) {
  if (patch.key == "world") {
    try {
      apply_world_patch(document, patch);
    } catch (const ScenarioError& e) {
      for (const auto& m : e.messages()) diagnostics.error(m);
    }
    return;
  }
  set_document_key(document, patch.key, patch.value(), diagnostics, patch.origin);
}

namespace {
// A plugin slot's document table: "disturbance", "trigger", "controller",
// "policy", or one [[disturbance]] entry.
void drop_file_config_on_swap(const toml::table& document, toml::table& slot, const std::string& default_plugin,
                              const toml::node& new_plugin) {
  const toml::node* old_node = slot.get("plugin");
  const std::string old_plugin = old_node && old_node->is_string() ? old_node->as_string()->get() : default_plugin;
  toml::table* config = slot.get_as<toml::table>("config");
  if (!config || !new_plugin.is_string() || new_plugin.as_string()->get() == old_plugin) return;
  // The file's keys were the old plugin's; keys given by an option stay (they
  // name the new plugin's keys, whatever their order on the command line).
  const auto& file = document.source().path;
  const std::string world = world_file_of(document);  // the world file's keys are the file's too
  std::vector<std::string> from_file;
  for (const auto& [key, node] : *config)
    if (node.source().path && node.source().begin.line != 0 &&
        ((file && *node.source().path == *file) || (!world.empty() && *node.source().path == world)))
      from_file.emplace_back(key.str());
  for (const auto& key : from_file) config->erase(key);
}
}  // namespace

void set_document_key(toml::table& document, const std::string& path, const toml::node& value, Diagnostics& diagnostics,
                      const std::string& origin) {
  if (path == "world") {  // not a key: the world replaced (a policy's or a condition's setting of it)
    ScenarioPatch patch;
    patch.key = path;
    patch.holder.insert_or_assign("v", value);
    patch.origin = origin;
    apply_scenario_patch(document, patch, diagnostics);
    return;
  }
  // Two ways to give one value: setting one drops the other, as the file gave it.
  for (const auto& [given, other] : {std::pair{"action.max_collective_thrust_n", "max_collective_thrust_per_weight"},
                                     std::pair{"action.max_collective_thrust_per_weight", "max_collective_thrust_n"}})
    if (path == given)
      if (toml::table* action = document["action"].as_table()) action->erase(other);
  bool holds_table = value.is_table();
  if (const toml::array* array = value.as_array())
    for (const auto& item : *array) holds_table |= item.is_table() || item.is_array_of_tables();
  if (holds_table) {
    diagnostics.error(origin + " " + path + ": the value is a table; " +
                      (origin == "--set" ? "--set sets" : "give") + " one key: " + path + ".<key>=value");
    return;
  }
  // <slot>.plugin or disturbance.<i>.plugin: a swap drops the file's config of the old plugin.
  const std::string plugin_slot = [&]() -> std::string {
    if (!path.ends_with(".plugin")) return "";
    const std::string slot = path.substr(0, path.size() - 7);
    if (slot == "disturbance" || slot == "trigger" || slot == "controller" || slot == "policy") return slot;
    const bool entry = slot.rfind("disturbance.", 0) == 0 && slot.size() > 12 &&
                       slot.find_first_not_of("0123456789", 12) == std::string::npos;
    return entry ? "disturbance" : "";
  }();
  toml::table* table = &document;
  size_t start = 0;
  while (true) {
    auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) {
      diagnostics.error(origin + " " + path + ": empty key in '" + path + "'");
      return;
    }
    if (dot == std::string::npos) {
      if (const toml::node* existing = table->get(key); existing && existing->is_table()) {
        diagnostics.error(origin + " " + path + ": '" + path + "' is a table; --set sets one of its keys: " + path +
                          ".<key>=value");
        return;
      }
      if (key == "plugin" && !plugin_slot.empty())
        drop_file_config_on_swap(document, *table, default_plugin_name(plugin_slot), value);
      toml::table holder = labelled_value(value, origin);
      table->insert_or_assign(key, std::move(*holder.get("v")));
      return;
    }
    toml::node* next = table->get(key);
    if (!next) next = &table->insert_or_assign(key, std::move(*labelled_value(toml::table{}, origin).get("v"))).first->second;
    const auto after = path.find('.', dot + 1);
    const std::string index = path.substr(dot + 1, after == std::string::npos ? std::string::npos : after - dot - 1);
    const bool numeric = !index.empty() && index.find_first_not_of("0123456789") == std::string::npos;
    // The one list of tables a scenario has: a single [disturbance] table
    // becomes a list when an override names an entry by index.
    if (table == &document && key == "disturbance" && numeric && after != std::string::npos && next->is_table()) {
      toml::array list;
      list.push_back(std::move(*next->as_table()));
      next = &table->insert_or_assign(key, std::move(list)).first->second;
    }
    if (toml::array* entries = next->as_array(); entries && entries->is_array_of_tables() && !entries->empty()) {
      // [[disturbance]]: entry <i> by index (disturbance.1.config.x), one past the
      // last adds an entry (disturbance.1.plugin=wind), or the only one without.
      if (numeric && after != std::string::npos) {
        const size_t i = std::stoul(index);
        if (i > entries->size()) {
          diagnostics.error(origin + " " + path + ": '" + key + "' has " + std::to_string(entries->size()) +
                            " entries (0 to " + std::to_string(entries->size() - 1) + "; " +
                            std::to_string(entries->size()) + " adds one)");
          return;
        }
        if (i == entries->size()) entries->push_back(toml::table{});
        next = entries->get(i);
        dot = after;
      } else if (entries->size() == 1) {
        next = entries->get(0);
      } else {
        diagnostics.error(origin + " " + path + ": '" + key + "' has " + std::to_string(entries->size()) +
                          " entries; name one by index: " + key + ".<0.." + std::to_string(entries->size() - 1) +
                          ">." + path.substr(dot + 1));
        return;
      }
    }
    if (!next->is_table()) {
      diagnostics.error(origin + " " + path + ": '" + key + "' is not a table");
      return;
    }
    table = next->as_table();
    start = dot + 1;
  }
}

}  // namespace recoil
