#include "recoil/core/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil {

namespace {

namespace fs = std::filesystem;

// Applies "a.b.c=value" to the document, creating tables on the way.
void apply_override(toml::table& document, const std::string& assignment, Diagnostics& diagnostics) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    diagnostics.error("--set " + assignment + ": expected key=value");
    return;
  }
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (text.find_first_of("\r\n") != std::string::npos) {
    // TOML would read the next line as another key and drop it from view.
    diagnostics.error("--set " + path + ": the value has a line break; --set sets one key to a one-line value");
    return;
  }
  toml::table* table = &document;
  size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) {
      diagnostics.error("--set " + assignment + ": empty key in '" + path + "'");
      return;
    }
    if (dot == std::string::npos) {
      toml::table holder;
      try {
        holder = toml::parse("v = " + text, std::string_view("--set"));
      } catch (const toml::parse_error&) {
        holder.insert_or_assign("v", text);  // bare words are strings
      }
      const toml::node& value = *holder.get("v");
      bool holds_table = value.is_table();
      if (const toml::array* array = value.as_array())
        for (const auto& item : *array) holds_table |= item.is_table() || item.is_array_of_tables();
      if (holds_table) {
        diagnostics.error("--set " + path + ": the value is a table; --set sets one key: " + path + ".<key>=value");
        return;
      }
      if (const toml::node* existing = table->get(key); existing && existing->is_table()) {
        diagnostics.error("--set " + path + ": '" + path + "' is a table; --set sets one of its keys: " + path +
                          ".<key>=value");
        return;
      }
      table->insert_or_assign(key, value);
      return;
    }
    toml::node* next = table->get(key);
    if (!next) next = &table->insert_or_assign(key, toml::table{}).first->second;
    if (!next->is_table()) {
      diagnostics.error("--set " + assignment + ": '" + key + "' is not a table");
      return;
    }
    table = next->as_table();
    start = dot + 1;
  }
}

PluginChoice read_plugin_slot(TableReader& root, toml::table& document, const std::string& slot,
                              const std::string& default_plugin, Diagnostics& diagnostics) {
  TableReader reader = root.child(slot);
  PluginChoice choice;
  choice.location = reader.location("plugin");
  choice.name_or_path = reader.text("plugin", default_plugin);
  if (choice.name_or_path.empty()) diagnostics.error(choice.location + ": must name a plugin");
  if (reader.take_table("config")) {
    // A toml++ copy drops source positions: move the table out so messages
    // about its keys keep their file:line, and leave a copy in the document.
    toml::table& config = *document[slot]["config"].as_table();
    choice.config = std::move(config);
    config = choice.config;
  }
  reader.finish();
  return choice;
}

Scenario read_document(toml::table document, const std::string& file, const std::vector<std::string>& overrides) {
  Diagnostics diagnostics;
  for (const auto& assignment : overrides) apply_override(document, assignment, diagnostics);

  Scenario s;
  s.file = file;
  s.base_dir = fs::absolute(fs::path(file)).parent_path().string();
  TableReader root(&document, "", file, diagnostics, s.resolved);

  {
    TableReader r = root.child("scenario");
    s.name = r.text("name", s.name);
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
    const double max_thrust_n = 4 * a.max_rotor_thrust_n();
    const double weight_n = a.mass_kg * a.gravity_m_s2;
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
    a.max_collective_thrust_n = r.number("max_collective_thrust_n", a.max_collective_thrust_n, Range::positive());
    a.max_body_rate_rad_s = r.number("max_body_rate_rad_s", a.max_body_rate_rad_s, {0.0, 100.0, true});
    a.yaw_rate_rad_s = r.number("yaw_rate_rad_s", a.yaw_rate_rad_s, Range::between(-100, 100));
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
    if (sh.fire_time_max_s < sh.fire_time_min_s)
      diagnostics.error(r.location("fire_time_max_s") + ": must be >= fire_time_min_s");
    if (sh.jitter_s >= sh.lead_time_s)
      diagnostics.error(r.location("jitter_s") + ": must be smaller than lead_time_s, or the shot could land before the warning");
    // A shot that lands after the episode's end never happens. Legitimate for a
    // short check of the physics, so a warning, not an error.
    const double episode_s = s.timing.episode_steps * s.timing.policy_dt_s;
    const double earliest_s = sh.fire_time_min_s + sh.lead_time_s - sh.jitter_s;
    const double latest_s = sh.fire_time_max_s + sh.lead_time_s + sh.jitter_s;
    std::ostringstream w;
    if (sh.enabled && earliest_s >= episode_s)
      w << r.location("fire_time_min_s") << ": the earliest shot lands at " << earliest_s << " s, after the episode ends at "
        << episode_s << " s (timing.episode_steps): no episode has a shot (shot.enabled = false says so)";
    else if (sh.enabled && latest_s >= episode_s)
      w << r.location("fire_time_max_s") << ": shots can land up to " << latest_s << " s, after the episode ends at "
        << episode_s << " s (timing.episode_steps): some episodes have no shot";
    if (!w.str().empty()) s.warnings.push_back(w.str());
    r.finish();
  }
  {
    TableReader r = root.child("reward");
    RewardParams& w = s.reward;
    w.alpha_per_m = r.number("alpha_per_m", w.alpha_per_m, Range::positive());
    w.effort_weight = r.number("effort_weight", w.effort_weight, Range::non_negative());
    w.crash_penalty = r.number("crash_penalty", w.crash_penalty, Range::non_negative());
    w.max_error_m = r.number("max_error_m", w.max_error_m, Range::positive());
    w.aim_weight = r.number("aim_weight", w.aim_weight, Range::non_negative());
    w.aim_scale_rad = r.number("aim_scale_rad", w.aim_scale_rad, {0.0, M_PI, true});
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
  s.disturbance = read_plugin_slot(root, document, "disturbance", "recoil_impulse", diagnostics);
  s.trigger = read_plugin_slot(root, document, "trigger", "pulse", diagnostics);
  s.controller = read_plugin_slot(root, document, "controller", "rate_pid", diagnostics);
  s.policy = read_plugin_slot(root, document, "policy", "position_hold", diagnostics);
  {
    TableReader r = root.child("plugins");
    for (const auto& dir : r.text_list("search_path")) {
      fs::path p(dir);
      const std::string folder = (p.is_absolute() ? p : fs::path(s.base_dir) / p).lexically_normal().string();
      std::error_code ec;
      if (!fs::is_directory(folder, ec))
        diagnostics.error(r.location("search_path") + ": no folder " + folder +
                          (fs::exists(folder, ec) ? " (it is a file)" : ""));
      s.plugin_search_path.push_back(folder);
    }
    r.finish();
  }
  // Sections owned by other commands; each checks its own keys.
  for (const char* section : {"train", "eval", "sweep"}) root.accept(section);
  root.finish();
  diagnostics.throw_if_any();
  s.document = std::move(document);
  return s;
}

std::string parse_error_message(const toml::parse_error& e, const std::string& file) {
  return file + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
         ": malformed TOML: " + std::string(e.description());
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides) {
  toml::table document;
  try {
    document = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ScenarioError({parse_error_message(e, file)});
  }
  return read_document(std::move(document), file, overrides);
}

Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  std::string text;
  try {
    text = read_input_file(file, "scenario file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
  return parse_scenario(text, file, overrides);
}

}  // namespace recoil
