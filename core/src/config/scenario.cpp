#include "recoil/core/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/resolved_scenario.hpp"
#include "recoil/core/table_reader.hpp"
#include "mission_keys.hpp"
#include "world_merge.hpp"

namespace recoil {

namespace {

namespace fs = std::filesystem;

}  // namespace

namespace {

// One plugin slot from its table. `source` is the same table in the document,
// from which the config table is moved to keep its source lines.
PluginChoice read_plugin_entry(TableReader reader, toml::table* source, const std::string& default_plugin,
                               Diagnostics& diagnostics) {
  PluginChoice choice;
  choice.location = reader.location("plugin");
  choice.name_or_path = reader.text("plugin", default_plugin);
  if (choice.name_or_path.empty()) diagnostics.error(choice.location + ": must name a plugin");
  if (reader.take_table("config")) {
    // A toml++ copy drops source positions: move the table out so messages
    // about its keys keep their file:line, and leave a copy in the document.
    toml::table& config = *(*source)["config"].as_table();
    for (const auto& [key, node] : config) choice.config_origins[std::string(key.str())] = node_location(reader.file(), node);
    choice.config = std::move(config);
    config = choice.config;
  }
  choice.slot = reader.prefix();
  reader.finish();
  return choice;
}

PluginChoice read_plugin_slot(TableReader& root, toml::table& document, const std::string& slot,
                              const std::string& default_plugin, Diagnostics& diagnostics) {
  return read_plugin_entry(root.child(slot), document[slot].as_table(), default_plugin, diagnostics);
}

// `[disturbance]` (a list of one) or `[[disturbance]]` entries, addressed as disturbance.<i>.
std::vector<PluginChoice> read_disturbances(TableReader& root, toml::table& document, Diagnostics& diagnostics) {
  toml::array* entries = document["disturbance"].as_array();
  if (!entries) {
    // Moved in, not copied from an initializer list: a toml++ copy drops the config's source lines.
    std::vector<PluginChoice> one;
    one.push_back(read_plugin_slot(root, document, "disturbance", default_plugin_name("disturbance"), diagnostics));
    return one;
  }
  root.take("disturbance");
  std::vector<PluginChoice> choices;
  if (entries->empty() || !entries->is_array_of_tables()) {
    diagnostics.error(root.location("disturbance") +
                      ": expected [disturbance] or [[disturbance]] tables (plugin = \"none\" for no disturbance)");
    return choices;
  }
  std::vector<toml::table> resolved(entries->size());
  for (size_t i = 0; i < entries->size(); ++i) {
    toml::table* entry = entries->get(i)->as_table();
    const std::string slot = "disturbance." + std::to_string(i);
    // An entry is a plugin of its own: without a name it would silently be a second recoil_impulse.
    if (!entry->contains("plugin"))
      diagnostics.error(node_location(root.file(), *entry) + ": " + slot +
                        ": a [[disturbance]] entry names its plugin (plugin = \"recoil_impulse\", \"none\", ...)");
    TableReader reader(entry, slot, root.file(), diagnostics, resolved[i]);
    choices.push_back(read_plugin_entry(std::move(reader), entry, default_plugin_name("disturbance"), diagnostics));
  }
  toml::array out;
  for (auto& table : resolved) out.push_back(std::move(table));
  root.resolve("disturbance", std::move(out));
  return choices;
}

// airframe.rotors: a layout name, or a list of { position_m = [x, y, z], spin = ±1 }.
void read_rotors(TableReader& r, AirframeParams& a, Diagnostics& diagnostics) {
  const toml::node* node = r.take("rotors");
  if (!node || node->is_string()) {
    a.rotor_layout = node ? node->as_string()->get() : "quad_x";
    if (!named_rotor_layout(a.rotor_layout, a.arm_length_m, a.rotor_position_m, a.rotor_spin)) {
      std::string names;
      for (const auto& n : rotor_layout_names()) names += (names.empty() ? "\"" : ", \"") + n + "\"";
      const std::string near = closest_match(a.rotor_layout, rotor_layout_names());
      diagnostics.error(r.location("rotors") + ": \"" + a.rotor_layout + "\" is not a rotor layout" +
                        (near.empty() ? "" : " (did you mean \"" + near + "\"?)") + "; the layouts are " + names +
                        ", or a list of { position_m = [x, y, z], spin = 1 or -1 }");
      named_rotor_layout("quad_x", a.arm_length_m, a.rotor_position_m, a.rotor_spin);
      return;
    }
    r.resolve("rotors", a.rotor_layout);
    return;
  }
  const toml::array* list = node->as_array();
  if (!list) {
    diagnostics.error(r.location("rotors") + ": expected a layout name or a list of { position_m = [x, y, z], spin = 1 or -1 }");
    return;
  }
  a.rotor_layout = "list";
  a.rotor_position_m.clear();
  a.rotor_spin.clear();
  if (list->size() < kMinRotors || list->size() > kMaxRotors) {
    diagnostics.error(r.location("rotors") + ": " + std::to_string(list->size()) + " rotors; an airframe has " +
                      std::to_string(kMinRotors) + " to " + std::to_string(kMaxRotors));
    return;
  }
  toml::array resolved;
  bool ok = true;
  for (size_t i = 0; i < list->size(); ++i) {
    const toml::node& item = *list->get(i);
    const std::string where = node_location(r.file(), item) + ": " + r.prefix() + ".rotors[" + std::to_string(i) + "]";
    const toml::table* rotor = item.as_table();
    if (!rotor) {
      diagnostics.error(where + ": expected { position_m = [x, y, z], spin = 1 or -1 }");
      ok = false;
      continue;
    }
    toml::table resolved_rotor;
    TableReader reader(rotor, r.prefix() + ".rotors[" + std::to_string(i) + "]", r.file(), diagnostics, resolved_rotor);
    if (!rotor->contains("position_m")) diagnostics.error(where + ": position_m = [x, y, z] (m, body frame) is missing");
    if (!rotor->contains("spin")) diagnostics.error(where + ": spin = 1 or -1 is missing");
    ok = ok && rotor->contains("position_m") && rotor->contains("spin");
    const std::array<double, 3> position = reader.vec3("position_m", {0, 0, 0}, Range::between(-100, 100));
    const double spin = reader.number("spin", 1.0);
    if (rotor->contains("spin") && spin != 1.0 && spin != -1.0) {
      diagnostics.error(reader.location("spin") + ": must be 1 or -1 (the sense of the rotor's yaw reaction torque)");
      ok = false;
    }
    reader.finish();
    a.rotor_position_m.insert(a.rotor_position_m.end(), position.begin(), position.end());
    a.rotor_spin.push_back(spin);
    resolved.push_back(std::move(resolved_rotor));
  }
  r.resolve("rotors", std::move(resolved));
  if (!ok || !diagnostics.empty()) return;
  double arm_m = 0;
  for (uint32_t i = 0; i < a.rotor_count(); ++i)
    arm_m = std::max(arm_m, std::hypot(a.rotor_position_m[3 * i], a.rotor_position_m[3 * i + 1]));
  // A resolved scenario carries both: accept arm_length_m when it agrees.
  if (r.take("arm_length_m") && std::abs(a.arm_length_m - arm_m) > 1e-9 * std::max(1.0, arm_m)) {
    std::ostringstream m;
    m << r.location("arm_length_m") << ": is " << a.arm_length_m << " m but the rotor list's largest |(x, y)| is "
      << arm_m << " m; leave arm_length_m out when airframe.rotors is a list";
    diagnostics.error(m.str());
  }
  a.arm_length_m = arm_m;
  r.resolve("arm_length_m", arm_m);
}

// The geometry must make every wrench, and hover with every rotor pushing.
void check_rotor_geometry(TableReader& r, const AirframeParams& a, Diagnostics& diagnostics) {
  try {
    const Mixer mixer = a.mixer();
    Wrench hover;
    hover.thrust_n = a.weight_n();
    const RotorValues f = mixer.thrusts_from_wrench_n(hover);
    for (uint32_t i = 0; i < a.rotor_count(); ++i)
      if (!(f[i] > 0)) {
        diagnostics.error(r.location("rotors") + ": rotor " + std::to_string(i + 1) +
                          " would have to pull down to hover (the rotors do not surround the centre of mass)");
        return;
      }
  } catch (const std::invalid_argument& e) {
    diagnostics.error(r.location("rotors") + ": " + e.what());
  }
}

// The name goes into titles, tables and provenance.toml: one short line.
void check_scenario_name(TableReader& r, std::string& name, Diagnostics& diagnostics) {
  if (name.size() > kMaxScenarioNameBytes) {
    diagnostics.error(r.location("name") + ": " + std::to_string(name.size()) + " bytes long; at most " +
                      std::to_string(kMaxScenarioNameBytes));
    name.resize(kMaxScenarioNameBytes);  // nothing echoes the rest
  } else if (const auto c = std::find_if(name.begin(), name.end(), [](unsigned char x) { return x < 0x20 || x == 0x7f; });
             c != name.end()) {
    diagnostics.error(r.location("name") + ": holds a control character (code " +
                      std::to_string(static_cast<unsigned char>(*c)) + "); a name is one line of text");
  }
}

Scenario read_document(toml::table document, const std::string& file, const std::vector<ScenarioPatch>& patches,
                       Diagnostics diagnostics = {}) {
  // The world first: the file's own, replaced by a "world" patch (--world), then every other patch on top.
  const bool world_replaced =
      std::any_of(patches.begin(), patches.end(), [](const ScenarioPatch& p) { return p.key == "world"; });
  if (world_replaced && document["world"].is_string()) document.erase("world");  // not read: replaced
  merge_own_world(document, file);
  for (const auto& patch : patches)
    if (patch.key == "world") apply_scenario_patch(document, patch, diagnostics);
  // Then the protocol's changes to its world: `world_set` belongs to the world flown; the
  // added disturbances (before --set, which may address them) and the cannon's scales (after,
  // on the cannon as the world and --set leave it) are the protocol's own: world_of leaves them out.
  apply_world_set(document, file, diagnostics);
  std::optional<toml::table> world_alone;
  const bool changes_cannon =
      has_protocol_cannon(document) || std::any_of(patches.begin(), patches.end(), [](const ScenarioPatch& p) {
        return p.key.rfind("cannon.", 0) == 0;  // --set cannon.duration_scale=2 on any protocol
      });
  if (changes_cannon) {
    world_alone = document;
    world_alone->erase("cannon");
    world_alone->erase("added_disturbance");
    apply_added_disturbances(document, file, diagnostics);
  }
  for (const auto& patch : patches)
    if (patch.key != "world") apply_scenario_patch(document, patch, diagnostics);
  std::optional<CannonRecoveryCap> recovery_cap;
  if (changes_cannon) recovery_cap = apply_cannon_scales(document, file, diagnostics);

  Scenario s;
  s.file = file;
  s.world_file = world_file_of(document);
  s.base_dir = folder_of_file(file);
  TableReader root(&document, "", file, diagnostics, s.resolved);

  {
    TableReader r = root.child("scenario");
    s.name = r.text("name", s.name);
    check_scenario_name(r, s.name, diagnostics);
    s.seed = static_cast<uint64_t>(r.integer("seed", 1, Range::non_negative()));
    s.num_envs = static_cast<uint32_t>(r.integer("envs", s.num_envs, Range::between(1, 1 << 20)));
    s.threads = static_cast<uint32_t>(r.integer("threads", 0, Range::between(0, 256)));
    s.episodes = static_cast<uint32_t>(r.integer("episodes", 1, Range::between(1, 100000)));
    r.finish();
  }
  {
    TableReader r = root.child("airframe");
    AirframeParams& a = s.airframe;
    a.mass_kg = r.number("mass_kg", a.mass_kg, Range::positive());
    a.inertia_kg_m2 = r.vec3("inertia_kg_m2", a.inertia_kg_m2, Range::positive());
    a.arm_length_m = r.number("arm_length_m", a.arm_length_m, Range::positive());
    // Beyond ~10 000 rad/s (~95 000 rpm) no propeller survives: a typo, not an airframe.
    a.max_rotor_speed_rad_s = r.number("max_rotor_speed_rad_s", a.max_rotor_speed_rad_s, {0.0, 1e4, true});
    a.thrust_coefficient = r.number("thrust_coefficient", a.thrust_coefficient, Range::positive());
    a.yaw_torque_per_thrust_m = r.number("yaw_torque_per_thrust_m", a.yaw_torque_per_thrust_m, Range::positive());
    a.rotor_time_constant_s = r.number("rotor_time_constant_s", a.rotor_time_constant_s, Range::between(0, 1));
    a.gravity_m_s2 = r.number("gravity_m_s2", a.gravity_m_s2, Range::non_negative());
    read_rotors(r, a, diagnostics);
    if (diagnostics.empty()) check_rotor_geometry(r, a, diagnostics);
    const double max_thrust_n = a.max_thrust_n();
    const double weight_n = a.weight_n();
    if (diagnostics.empty() && max_thrust_n <= weight_n) {
      std::ostringstream m;
      m << r.location("max_rotor_speed_rad_s") << ": the rotors cannot lift the airframe (max thrust " << max_thrust_n
        << " N <= weight " << weight_n << " N)";
      diagnostics.error(m.str());
    }
    r.finish();
  }
  {
    TableReader r = root.child("timing");
    TimingParams& t = s.timing;
    t.policy_dt_s = r.number("policy_dt_s", t.policy_dt_s, {0.0, 1.0, true});
    t.physics_substeps = static_cast<uint32_t>(r.integer("physics_substeps", t.physics_substeps, Range::between(1, 1000)));
    t.episode_steps = static_cast<uint32_t>(r.integer("episode_steps", t.episode_steps, Range::between(1, 10000000)));
    r.finish();
  }
  {
    TableReader r = root.child("action");
    ActionParams& a = s.action;
    // The thrust scaling in newtons, or per unit of the nominal weight (the same policy for a heavier drone).
    if (r.take("max_collective_thrust_per_weight")) {
      if (r.take("max_collective_thrust_n"))
        diagnostics.error(r.location("max_collective_thrust_per_weight") +
                          ": give the thrust scaling once, per weight or in N (also set: " +
                          r.location("max_collective_thrust_n") + ")");
      const double per_weight = r.number("max_collective_thrust_per_weight", 1.0, Range::between(0.01, 10.0));
      a.max_collective_thrust_n = per_weight * s.airframe.weight_n();
      if (!(a.max_collective_thrust_n > 0))
        diagnostics.error(r.location("max_collective_thrust_per_weight") + ": the airframe weighs nothing (gravity_m_s2 = 0)");
      r.resolve("max_collective_thrust_n", a.max_collective_thrust_n);
    } else {
      a.max_collective_thrust_n = r.number("max_collective_thrust_n", a.max_collective_thrust_n, Range::positive());
    }
    a.max_body_rate_rad_s = r.number("max_body_rate_rad_s", a.max_body_rate_rad_s, {0.0, 100.0, true});
    a.yaw_rate_rad_s = r.number("yaw_rate_rad_s", a.yaw_rate_rad_s, Range::between(-100, 100));
    const auto latency = r.range("latency_steps", {0, 0}, Range::between(0, 1000));
    if (latency[0] != std::floor(latency[0]) || latency[1] != std::floor(latency[1]))
      diagnostics.error(r.location("latency_steps") + ": expected whole policy steps");
    else if (latency[1] <= 1000 && latency[1] >= s.timing.episode_steps)
      diagnostics.error(r.location("latency_steps") + ": a latency of " + std::to_string(int64_t(latency[1])) +
                        " steps is not shorter than the episode (timing.episode_steps = " +
                        std::to_string(s.timing.episode_steps) + ")");
    a.latency_min_steps = static_cast<uint32_t>(latency[0]);
    a.latency_max_steps = static_cast<uint32_t>(latency[1]);
    r.finish();
  }
  {
    TableReader r = root.child("observation");
    ObservationParams& o = s.observation;
    o.history_steps = static_cast<uint32_t>(r.integer("history_steps", 0, Range::between(0, 1000)));
    o.position_noise_m = r.number("position_noise_m", 0, Range::non_negative());
    o.velocity_noise_m_s = r.number("velocity_noise_m_s", 0, Range::non_negative());
    o.attitude_noise = r.number("attitude_noise", 0, Range::non_negative());
    o.body_rate_noise_rad_s = r.number("body_rate_noise_rad_s", 0, Range::non_negative());
    r.finish();
  }
  {
    TableReader r = root.child("initial");
    InitialStateParams& i = s.initial;
    i.position_m = r.vec3("position_m", i.position_m, Range::non_negative());
    i.velocity_m_s = r.vec3("velocity_m_s", i.velocity_m_s, Range::non_negative());
    i.attitude_rad = r.vec3("attitude_rad", i.attitude_rad, Range::between(0, 3.14159265358979));
    i.body_rate_rad_s = r.vec3("body_rate_rad_s", i.body_rate_rad_s, Range::non_negative());
    r.finish();
  }
  {
    TableReader r = root.child("shot");
    ShotParams& sh = s.shot;
    sh.enabled = r.boolean("enabled", sh.enabled);
    sh.fire_time_min_s = r.number("fire_time_min_s", sh.fire_time_min_s, Range::non_negative());
    sh.fire_time_max_s = r.number("fire_time_max_s", sh.fire_time_max_s, Range::non_negative());
    sh.lead_time_s = r.number("lead_time_s", sh.lead_time_s, Range::positive());
    sh.jitter_s = r.number("jitter_s", sh.jitter_s, Range::non_negative());
    sh.false_alarm_probability = r.number("false_alarm_probability", 0, Range::between(0, 1));
    sh.unannounced_probability = r.number("unannounced_probability", 0, Range::between(0, 1));
    const auto lead_error = r.range("lead_error_s", {0, 0}, Range::between(-100, 100));
    sh.lead_error_s = {lead_error[0], lead_error[1]};
    const bool probabilities_in_range = sh.false_alarm_probability >= 0 && sh.false_alarm_probability <= 1 &&
                                        sh.unannounced_probability >= 0 && sh.unannounced_probability <= 1;
    if (probabilities_in_range && sh.false_alarm_probability + sh.unannounced_probability > 1)
      diagnostics.error(r.location("unannounced_probability") +
                        ": false_alarm_probability + unannounced_probability must not exceed 1 (they exclude each other)");
    if (sh.lead_time_s - sh.jitter_s + sh.lead_error_s.min <= 0)
      diagnostics.error(r.location("lead_error_s") + ": a lead error of " + std::to_string(sh.lead_error_s.min) +
                        " s lands the shot before the warning starts (lead_time_s - jitter_s + min must be > 0)");
    if (sh.fire_time_max_s < sh.fire_time_min_s)
      diagnostics.error(r.location("fire_time_max_s") + ": must be >= fire_time_min_s");
    if (sh.jitter_s >= sh.lead_time_s)
      diagnostics.error(r.location("jitter_s") + ": must be smaller than lead_time_s, or the shot could land before the warning");
    // A shot that lands after the episode's end never happens. Legitimate for a
    // short check of the physics, so a warning, not an error.
    const double episode_s = s.timing.episode_steps * s.timing.policy_dt_s;
    const double earliest_s = sh.fire_time_min_s + sh.lead_time_s - sh.jitter_s + sh.lead_error_s.min;
    const double latest_s = sh.fire_time_max_s + sh.lead_time_s + sh.jitter_s + sh.lead_error_s.max;
    std::ostringstream w;
    if (sh.enabled && earliest_s >= episode_s)
      w << r.location("fire_time_min_s") << ": the earliest shot lands at " << earliest_s << " s, after the episode ends at "
        << episode_s << " s (timing.episode_steps): no episode has a shot (shot.enabled = false says so)";
    else if (sh.enabled && latest_s >= episode_s)
      w << r.location("fire_time_max_s") << ": shots can land up to " << latest_s << " s, after the episode ends at "
        << episode_s << " s (timing.episode_steps): some episodes have no shot";
    if (!w.str().empty()) s.warnings.push_back(w.str());
    read_mission_keys(r, s, diagnostics);
    r.finish();
  }
  {
    TableReader r = root.child("payload");
    read_payload(r, s, diagnostics);
    r.finish();
  }
  {
    TableReader r = root.child("variation");
    VariationParams& v = s.variation;
    auto scale = [&](const char* key) {
      const auto range = r.range(key, {1, 1}, {0.0, 10.0, true});
      return DrawRange{range[0], range[1]};
    };
    v.mass_scale = scale("mass_scale");
    v.inertia_scale = scale("inertia_scale");
    v.thrust_coefficient_scale = scale("thrust_coefficient_scale");
    const auto lag = r.range("extra_rotor_time_constant_s", {0, 0}, Range::between(0, 1));
    v.extra_rotor_time_constant_s = {lag[0], lag[1]};
    // The weakest airframe drawn must still lift the heaviest.
    const AirframeParams& a = s.airframe;
    const double max_thrust_n = a.max_thrust_n() * v.thrust_coefficient_scale.min;
    const double weight_n = a.weight_n() * v.mass_scale.max;
    if (diagnostics.empty() && max_thrust_n <= weight_n) {
      std::ostringstream m;
      m << r.location("thrust_coefficient_scale") << ": the weakest rotors drawn cannot lift the heaviest airframe drawn (max thrust "
        << max_thrust_n << " N <= weight " << weight_n << " N)";
      diagnostics.error(m.str());
    }
    r.finish();
  }
  {
    TableReader r = root.child("reward");
    RewardParams& w = s.reward;
    w.alpha_per_m = r.number("alpha_per_m", w.alpha_per_m, Range::positive());
    w.effort_weight = r.number("effort_weight", w.effort_weight, Range::non_negative());
    w.squared_error_weight_per_m2 =
        r.number("squared_error_weight_per_m2", w.squared_error_weight_per_m2, Range::non_negative());
    w.squared_error_cap_m = r.number("squared_error_cap_m", w.squared_error_cap_m, Range::non_negative());
    w.crash_penalty = r.number("crash_penalty", w.crash_penalty, Range::non_negative());
    w.max_error_m = r.number("max_error_m", w.max_error_m, Range::positive());
    w.aim_weight = r.number("aim_weight", w.aim_weight, Range::non_negative());
    w.aim_scale_rad = r.number("aim_scale_rad", w.aim_scale_rad, {0.0, M_PI, true});
    w.aim_exponent = r.number("aim_exponent", w.aim_exponent, Range::between(0.25, 8.0));
    w.aim_window_s = r.number("aim_window_s", w.aim_window_s, Range::non_negative());
    r.finish();
  }
  {
    TableReader r = root.child("aim");
    AimParams& a = s.aim;
    std::array<double, 3> d = r.vec3("direction", a.direction);
    // Scaled by the largest component first, so that 1e300 does not overflow the norm.
    const bool finite = std::isfinite(d[0]) && std::isfinite(d[1]) && std::isfinite(d[2]);
    const double largest = finite ? std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) : NAN;
    if (finite && largest > 0)
      for (double& v : d) v /= largest;
    const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double horizontal = std::sqrt(d[0] * d[0] + d[1] * d[1]);
    if (!finite) {
      // out of range: vec3 said so
    } else if (!(largest > 0)) {
      diagnostics.error(r.location("direction") + ": a zero vector has no direction");
    } else if (!(horizontal > 1e-9 * norm)) {  // the azimuth of the aim error is taken about world z
      diagnostics.error(r.location("direction") + ": must not be vertical (the azimuth of the aim error is taken about world z)");
    } else {
      for (int k = 0; k < 3; ++k) a.direction[k] = d[k] / norm;
    }
    a.target_distance_m = r.number("target_distance_m", a.target_distance_m, Range::positive());
    r.finish();
  }
  // The cap needs the airframe as read (its thrust reserve), and is applied
  // to the cannon's table before the disturbances are read from it.
  if (recovery_cap) apply_cannon_recovery_cap(document, s.airframe, *recovery_cap, diagnostics);
  s.disturbances = read_disturbances(root, document, diagnostics);
  s.trigger = read_plugin_slot(root, document, "trigger", default_plugin_name("trigger"), diagnostics);
  s.controller = read_plugin_slot(root, document, "controller", default_plugin_name("controller"), diagnostics);
  s.policy = read_plugin_slot(root, document, "policy", default_plugin_name("policy"), diagnostics);
  {
    TableReader r = root.child("plugins");
    for (const auto& dir : r.text_list("search_path")) {
      const std::string folder = resolve_near(s.base_dir, dir);
      std::error_code ec;
      if (!fs::is_directory(folder, ec))
        diagnostics.error(r.location("search_path") + ": no folder " + folder +
                          (fs::exists(folder, ec) ? " (it is a file)" : ""));
      s.plugin_search_path.push_back(folder);
    }
    r.finish();
  }
  // Sections owned by other commands; each checks its own keys.
  for (const char* section : {"train", "eval", "sweep", "sitl"}) root.accept(section);
  // The world's values are in their sections: the resolved scenario stands alone (s.world_file names the file).
  root.take("world");
  root.finish();
  diagnostics.throw_if_any();
  // The thrust scaling resolved in newtons only: the resolved scenario reads back as it flew.
  if (toml::table* action = s.resolved["action"].as_table()) action->erase("max_collective_thrust_per_weight");
  s.document = std::move(document);
  if (world_alone) {
    // The world without the protocol's cannon ranges and added disturbances, and with every
    // patch of a world key that still has its entry there.
    const size_t world_entries = world_alone->get("disturbance") && (*world_alone)["disturbance"].as_array()
                                     ? (*world_alone)["disturbance"].as_array()->size()
                                     : 1;
    std::vector<ScenarioPatch> world_patches;
    for (const auto& patch : patches) {
      if (patch.key == "world" || !is_world_key(patch.key)) continue;
      if (patch.key.rfind("disturbance.", 0) == 0) {
        const std::string index = patch.key.substr(12, patch.key.find('.', 12) - 12);
        if (!index.empty() && std::all_of(index.begin(), index.end(), ::isdigit) && std::stoul(index) >= world_entries)
          continue;
      }
      world_patches.push_back(patch);
    }
    s.world_alone = resolved_with_plugin_configs(read_document(std::move(*world_alone), file, world_patches));
  }
  return s;
}


}  // namespace

std::string default_plugin_name(const std::string& slot) {
  if (slot == "disturbance") return "recoil_impulse";
  if (slot == "trigger") return "pulse";
  if (slot == "controller") return "rate_pid";
  return "position_hold";
}

std::string Scenario::disturbance_names() const {
  std::string names;
  for (const auto& d : disturbances) names += (names.empty() ? "" : "+") + d.name_or_path;
  return names;
}

namespace {
// The string overloads: each override parsed once into a patch; a bad one is
// reported with the scenario's own problems.
std::vector<ScenarioPatch> patches_of(const std::vector<std::string>& overrides, Diagnostics& diagnostics) {
  std::vector<ScenarioPatch> patches;
  for (const auto& assignment : overrides) try {
      patches.push_back(parse_scenario_patch(assignment, "--set"));
    } catch (const ScenarioError& e) {
      for (const auto& m : e.messages()) diagnostics.error(m);
    }
  return patches;
}
}  // namespace

Scenario parse_scenario_with_patches(const std::string& text, const std::string& file,
                                     const std::vector<ScenarioPatch>& patches) {
  return read_document(parse_scenario_document(text, file), file, patches);
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides) {
  toml::table document = parse_scenario_document(text, file);
  Diagnostics diagnostics;
  const auto patches = patches_of(overrides, diagnostics);
  return read_document(std::move(document), file, patches, std::move(diagnostics));
}

Scenario read_scenario_document_with_patches(toml::table document, const std::string& file,
                                             const std::vector<ScenarioPatch>& patches) {
  return read_document(std::move(document), file, patches);
}

Scenario read_scenario_document(toml::table document, const std::string& file,
                                const std::vector<std::string>& overrides) {
  Diagnostics diagnostics;
  const auto patches = patches_of(overrides, diagnostics);
  return read_document(std::move(document), file, patches, std::move(diagnostics));
}

namespace {
std::string read_scenario_file(const std::string& file) {
  try {
    return read_input_file(file, "scenario file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
}
}  // namespace

Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  return parse_scenario(read_scenario_file(file), file, overrides);
}

Scenario load_scenario_with_patches(const std::string& file, const std::vector<ScenarioPatch>& patches) {
  return parse_scenario_with_patches(read_scenario_file(file), file, patches);
}

}  // namespace recoil
