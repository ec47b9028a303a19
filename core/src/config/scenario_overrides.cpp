// Setting one dotted key of a scenario document (an override), with the
// value labelled by where it came from, and the plugin swap that drops the
// old plugin's file config.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"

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
  std::vector<std::string> from_file;
  for (const auto& [key, node] : *config)
    if (file && node.source().path && *node.source().path == *file && node.source().begin.line != 0)
      from_file.emplace_back(key.str());
  for (const auto& key : from_file) config->erase(key);
}
}  // namespace

void set_document_key(toml::table& document, const std::string& path, const toml::node& value, Diagnostics& diagnostics,
                      const std::string& origin) {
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
