#include "recoil/pipeline/policy_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "recoil/core/number_text.hpp"
#include "recoil/pipeline/rollout.hpp"

namespace recoil::pipeline {

namespace {

// The keys of `section` named in `keys` that the resolved scenario holds.
toml::table keys_of(const toml::table& resolved, const char* section, std::initializer_list<const char*> keys) {
  toml::table out;
  if (const toml::table* table = resolved[section].as_table())
    for (const char* key : keys)
      if (const toml::node* node = table->get(key)) out.insert_or_assign(key, *node);
  return out;
}

std::string text_of(const toml::node& node) {
  if (const auto* s = node.as_string()) return "'" + s->get() + "'";
  if (const auto* f = node.as_floating_point()) return number_text(f->get(), NumberFormat::significant(9));
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {  // element by element, so numbers read as the file wrote them
    std::string text = "[";
    for (size_t i = 0; i < a->size(); ++i) text += (i ? ", " : "") + text_of(*a->get(i));
    return text + "]";
  }
  std::ostringstream out;
  if (const auto* t = node.as_table()) out << "{" << toml::toml_formatter(*t) << "}";
  std::string text = out.str();
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

bool numbers_agree(double a, double b) {
  return a == b || std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b));
}

// Each difference of `flown` from `trained` under `path`, "path trained → flown".
void compare(const toml::node& trained, const toml::node* flown, const std::string& path, std::vector<std::string>& out) {
  if (!flown) {
    out.push_back(path + " " + text_of(trained) + " → absent");
    return;
  }
  if (const toml::table* t = trained.as_table()) {
    const toml::table* f = flown->as_table();
    if (!f) {
      out.push_back(path + " " + text_of(trained) + " → " + text_of(*flown));
      return;
    }
    for (const auto& [key, node] : *t) compare(node, f->get(key), path + "." + std::string(key.str()), out);
    return;
  }
  if (const toml::array* t = trained.as_array()) {
    const toml::array* f = flown->as_array();
    if (!f || f->size() != t->size()) {
      out.push_back(path + " " + text_of(trained) + " → " + text_of(*flown));
      return;
    }
    // An array of numbers (an inertia, a rotor position) is one item; of tables, one per entry.
    if (!t->is_array_of_tables()) {
      bool same = true;
      for (size_t i = 0; i < t->size(); ++i) {
        std::vector<std::string> one;
        compare(*t->get(i), f->get(i), path, one);
        same = same && one.empty();
      }
      if (!same) out.push_back(path + " " + text_of(trained) + " → " + text_of(*flown));
      return;
    }
    for (size_t i = 0; i < t->size(); ++i) compare(*t->get(i), f->get(i), path + "." + std::to_string(i), out);
    return;
  }
  const auto a = trained.value<double>(), b = flown->value<double>();
  const bool numbers = (trained.is_number() && flown->is_number());
  if (numbers ? !numbers_agree(*a, *b) : text_of(trained) != text_of(*flown))
    out.push_back(path + " " + text_of(trained) + " → " + text_of(*flown));
}

std::string plugin_of(const toml::node* slot) {
  const toml::table* t = slot ? slot->as_table() : nullptr;
  const auto name = t ? (*t)["plugin"].value<std::string>() : std::nullopt;
  return name ? *name : "";
}

std::string disturbance_names(const toml::node* list) {
  std::string names;
  if (const toml::array* a = list ? list->as_array() : nullptr)
    for (const auto& entry : *a) {
      if (!names.empty()) names += '+';  // (not a chained +: GCC 12 warns falsely)
      names += plugin_of(&entry);
    }
  return names;
}

}  // namespace

toml::table world_of(const toml::table& resolved) {
  toml::table world;
  if (const toml::table* airframe = resolved["airframe"].as_table()) world.insert_or_assign("airframe", *airframe);
  if (const toml::node* d = resolved.get("disturbance")) {
    if (const toml::array* entries = d->as_array()) world.insert_or_assign("disturbance", *entries);
    else if (const toml::table* one = d->as_table()) world.insert_or_assign("disturbance", toml::array{*one});
  }
  for (const char* slot : {"trigger", "controller", "payload"})
    if (const toml::table* table = resolved[slot].as_table()) world.insert_or_assign(slot, *table);
  world.insert_or_assign("action", keys_of(resolved, "action", {"max_collective_thrust_n", "max_body_rate_rad_s", "yaw_rate_rad_s"}));
  world.insert_or_assign("timing", keys_of(resolved, "timing", {"policy_dt_s", "physics_substeps"}));
  world.insert_or_assign("observation", keys_of(resolved, "observation", {"history_steps"}));
  world.insert_or_assign("shot", keys_of(resolved, "shot", {"lead_time_s"}));
  return world;
}

// A protocol that widens its world's cannon flies in the world without the widening.
toml::table world_of(VecEnv& env) {
  const toml::table& alone = env.scenario().world_alone;
  return world_of(alone.empty() ? resolved_scenario(env) : alone);
}

std::string world_toml(const toml::table& world) {
  std::ostringstream out;
  out << toml::toml_formatter(world);
  return out.str();
}

toml::table training_world(const PolicyRecord& r) {
  if (!r.world.empty()) return r.world;
  toml::table world;
  world.insert_or_assign("action", toml::table{{"max_collective_thrust_n", r.max_collective_thrust_n},
                                               {"max_body_rate_rad_s", r.max_body_rate_rad_s}});
  world.insert_or_assign("timing", toml::table{{"policy_dt_s", r.policy_dt_s}});
  world.insert_or_assign("observation", toml::table{{"history_steps", static_cast<int64_t>(r.history_steps)}});
  if (!r.trigger_plugin.empty()) {
    toml::table trigger{{"plugin", r.trigger_plugin}};
    try {
      trigger.insert_or_assign("config", toml::parse(r.trigger_config_toml));
    } catch (const toml::parse_error&) {
      // unreadable: the plugin alone is compared
    }
    world.insert_or_assign("trigger", std::move(trigger));
  }
  if (!r.disturbance_plugin.empty()) {
    toml::array entries;
    std::stringstream names(r.disturbance_plugin);
    for (std::string name; std::getline(names, name, '+');) entries.push_back(toml::table{{"plugin", name}});
    world.insert_or_assign("disturbance", std::move(entries));
  }
  return world;
}

std::string world_mismatch(const PolicyRecord& record, const toml::table& flown) {
  toml::table trained = training_world(record);
  std::vector<std::string> differences;
  // The trigger and the cannon first, in words; then every other item by key.
  if (record.observes_trigger) {
    const std::string was = plugin_of(trained.get("trigger")), is = plugin_of(flown.get("trigger"));
    if (!trained.contains("trigger"))
      differences.push_back("the policy file does not record its training trigger; it flies under '" + is + "'");
    else if (was != is)
      differences.push_back("trained with trigger '" + was + "', flies under '" + is + "'");
    else if (const toml::node* config = trained["trigger"]["config"].node()) {
      std::vector<std::string> config_differences;
      compare(*config, flown["trigger"]["config"].node(), "trigger.config", config_differences);
      for (const auto& d : config_differences) differences.push_back("trained with trigger '" + was + "' configured " + d);
    }
  }
  trained.erase("trigger");
  if (trained.contains("disturbance")) {
    const std::string was = disturbance_names(trained.get("disturbance")), is = disturbance_names(flown.get("disturbance"));
    if (was != is) {
      differences.push_back("trained against disturbance '" + was + "', flies '" + is + "'");
      trained.erase("disturbance");
    }
  }
  for (const auto& [key, node] : trained) compare(node, flown.get(key), std::string(key.str()), differences);
  if (differences.empty()) return "";
  constexpr size_t kShown = 8;
  std::string line = "flown in another world than it was trained in: ";
  for (size_t i = 0; i < std::min(differences.size(), kShown); ++i) line += (i ? "; " : "") + differences[i];
  if (differences.size() > kShown) line += "; and " + std::to_string(differences.size() - kShown) + " more";
  return line;
}

std::string training_conditions(const PolicyRecord& r) {
  if (r.disturbance_plugin.empty() && r.trigger_plugin.empty()) return "";
  const bool recoil = !r.disturbance_plugin.empty() && r.disturbance_plugin != "none";
  const bool warned = r.observes_trigger && r.trigger_plugin != "none";
  std::string text = recoil ? "trained with " + r.disturbance_plugin : "trained without a disturbance";
  text += warned ? ", warned by " + r.trigger_plugin : ", no warning";
  return text;
}

}  // namespace recoil::pipeline
