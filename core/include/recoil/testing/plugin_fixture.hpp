// recoil::testing::PluginFixture — exercise one plugin without the simulator.
//
// Header-only; needs the SDK headers and <dlfcn.h> (link ${CMAKE_DL_LIBS}).
// It does what the host does around a plugin: loads the library, checks the
// ABI version (before reading anything else) and the descriptor size, resolves
// the configuration (defaults, type and range checks, unknown keys rejected),
// creates the instance, and owns every batch buffer.
//
//   recoil::testing::PluginFixture fx(RECOIL_PLUGIN_DIR "/trigger_pulse.so", 4);
//   fx.set("level", 0.5);
//   fx.setup().lead_time_s = 1.0;            // before create()
//   fx.create();                             // std::runtime_error on any failure
//   fx.reset_all();
//   fx.time_s[0] = 0.2; fx.fire_time_s[0] = 0.0; fx.expected_shot_time_s[0] = 0.5;
//   fx.step(fx.setup().policy_dt_s);
//   EXPECT_EQ(fx.trigger[0], 0.5);
//
// Buffers are public, one row per environment, laid out as in the batch:
// time_s[n], position_m[3n], rotor_speed_rad_s[N n], ...,
// state[n * state_doubles_per_env], with N = setup().rotor_count. Defaults:
// the paper's X quadrotor (set_rotors() for another), hover at the set point
// (zeros), identity attitude (also in every observation frame's R), no shot
// (fire, expected and shot times +inf, facts 0), rng[i] = seed + i. Like the
// host, the fixture hands each kind only its own fields and NULL for the
// others (plugin_abi.h: a trigger gets no shot_time_s, a controller no shot
// time at all, only a RECOIL_FLAG_PRIVILEGED policy the shot facts; state is
// NULL when the plugin keeps none); `hand_every_field = true` hands every
// field to every kind instead.
// step() does not advance time_s: set the inputs, step, read the outputs.
// Before each step the outputs of the plugin's kind are filled with NaN, so a
// plugin that leaves an output unwritten fails visibly.
#pragma once

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "recoil/plugin_abi.h"

namespace recoil::testing {

class PluginFixture {
 public:
  static constexpr uint64_t kDefaultSeed = 12345;

  // Loads the plugin library at `library_path` (dlopen).
  PluginFixture(const std::string& library_path, uint32_t num_envs) : num_envs_(num_envs), source_(library_path) {
    handle_ = dlopen(library_path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) throw std::runtime_error("cannot load plugin '" + library_path + "': " + last_dl_error());
    const auto abi_version = reinterpret_cast<recoil_plugin_abi_version_fn>(symbol("recoil_plugin_abi_version"));
    const uint32_t version = abi_version();
    if (version != RECOIL_ABI_VERSION) fail_loading(abi_refusal(version, "plugin"));
    const auto entry = reinterpret_cast<recoil_plugin_entry_fn>(symbol("recoil_plugin_entry"));
    plugin_ = entry();
    if (!plugin_) fail_loading("recoil_plugin_entry() returned NULL");
    check_descriptor();
    allocate_buffers();
  }

  // Uses a plugin linked into the test executable.
  PluginFixture(const recoil_plugin* plugin, uint32_t num_envs)
      : num_envs_(num_envs), source_("<linked plugin>"), plugin_(plugin) {
    if (!plugin_) throw std::runtime_error("PluginFixture: plugin descriptor is NULL");
    check_descriptor();
    allocate_buffers();
  }

  PluginFixture(const PluginFixture&) = delete;
  PluginFixture& operator=(const PluginFixture&) = delete;

  ~PluginFixture() {
    destroy_instance();
    if (handle_) dlclose(handle_);
  }

  // --- configuration (before create()) ---------------------------------------
  void set(const std::string& key, double value) { numbers_[key] = value; }
  void set_text(const std::string& key, const std::string& value) { texts_[key] = value; }
  std::string base_dir = ".";  // recoil_config.base_dir
  bool hand_every_field = false;  // true: no NULL fields, whatever the kind

  // The setup given to create(), pre-filled with the paper's airframe.
  recoil_setup& setup() { return setup_; }

  // Another rotor geometry (before create()): positions [3 n] m, spins [n].
  void set_rotors(const std::vector<double>& position_m, const std::vector<double>& spin) {
    if (position_m.size() != 3 * spin.size()) throw std::invalid_argument("PluginFixture::set_rotors: 3 positions per spin");
    rotor_position_m_ = position_m;
    rotor_spin_ = spin;
    setup_.rotor_count = static_cast<uint32_t>(spin.size());
    setup_.rotor_position_m = rotor_position_m_.data();
    setup_.rotor_spin = rotor_spin_.data();
    resize_setup_dependent_buffers();
  }

  // Resolves the configuration like the host and creates the instance.
  // Throws std::runtime_error naming the key (bad config) or carrying the
  // plugin's message (create() returned NULL). May be called again to
  // recreate the instance with a changed configuration.
  void create() {
    destroy_instance();
    resolve_config();
    setup_.struct_size = sizeof(recoil_setup);
    setup_.num_envs = num_envs_;
    resize_setup_dependent_buffers();
    const recoil_config config{resolved_numbers_.data(), resolved_text_pointers_.data(),
                               static_cast<uint32_t>(resolved_numbers_.size()), base_dir.c_str()};
    recoil_error error{};
    instance_ = plugin_->create(&config, &setup_, &error);
    if (!instance_) fail("create() failed: " + std::string(error.message));
  }

  // --- running -----------------------------------------------------------------
  void reset_all() {
    std::vector<uint32_t> all(num_envs_);
    std::iota(all.begin(), all.end(), 0u);
    reset(all);
  }

  // reset() for the given environments (indices into the whole batch).
  void reset(const std::vector<uint32_t>& env_index) {
    require_instance("reset");
    const recoil_batch view = batch(0, num_envs_, setup_.physics_dt_s);
    recoil_error error{};
    if (plugin_->reset(instance_, &view, env_index.data(), static_cast<uint32_t>(env_index.size()), &error) != 0)
      fail("reset() failed: " + std::string(error.message));
  }

  // One step over every environment covering [time_s, time_s + dt_s).
  void step(double dt_s) { step_range(0, num_envs_, dt_s); }

  // One step over environments [first_env, first_env + count), as a host
  // splitting the batch across threads would call it.
  void step_range(uint32_t first_env, uint32_t count, double dt_s) {
    require_instance("step");
    if (first_env + count > num_envs_) throw std::out_of_range("PluginFixture::step_range beyond num_envs");
    poison_outputs(first_env, count);
    const recoil_batch view = batch(first_env, count, dt_s);
    recoil_error error{};
    if (plugin_->step(instance_, &view, &error) != 0) fail("step() failed: " + std::string(error.message));
  }

  // The batch view the fixture hands to the plugin (pointers offset to first_env).
  recoil_batch batch(uint32_t first_env, uint32_t count, double dt_s) {
    const size_t e = first_env;
    recoil_batch view{};
    view.struct_size = sizeof(recoil_batch);
    view.count = count;
    view.first_env = first_env;
    view.observation_size = setup_.observation_size;
    view.dt_s = dt_s;
    view.rotor_count = setup_.rotor_count;
    view.time_s = time_s.data() + e;
    view.fire_time_s = fire_time_s.data() + e;
    view.expected_shot_time_s = expected_shot_time_s.data() + e;
    view.shot_time_s = shot_time_s.data() + e;
    view.position_m = position_m.data() + 3 * e;
    view.velocity_m_s = velocity_m_s.data() + 3 * e;
    view.attitude_wxyz = attitude_wxyz.data() + 4 * e;
    view.body_rate_rad_s = body_rate_rad_s.data() + 3 * e;
    view.rotor_speed_rad_s = rotor_speed_rad_s.data() + setup_.rotor_count * e;
    view.command = command.data() + 4 * e;
    view.observation = observation.data() + setup_.observation_size * e;
    view.state = state.data() + plugin_->state_doubles_per_env * e;
    view.rng = rng.data() + e;
    view.force_body_n = force_body_n.data() + 3 * e;
    view.torque_body_nm = torque_body_nm.data() + 3 * e;
    view.trigger = trigger.data() + e;
    view.rotor_speed_cmd_rad_s = rotor_speed_cmd_rad_s.data() + setup_.rotor_count * e;
    view.action = action.data() + setup_.action_size * e;
    view.shot_impulse_body_n_s = shot_impulse_body_n_s.data() + 3 * e;
    view.shot_duration_s = shot_duration_s.data() + e;
    if (plugin_->state_doubles_per_env == 0) view.state = nullptr;  // as the host: no state, no pointer
    if (!hand_every_field) keep_own_fields(view);
    return view;
  }

  // Reseeds every environment's stream: rng[i] = base_seed + i.
  void seed_rng(uint64_t base_seed) {
    for (uint32_t i = 0; i < num_envs_; ++i) rng[i] = base_seed + i;
  }

  const recoil_plugin& plugin() const { return *plugin_; }
  uint32_t num_envs() const { return num_envs_; }
  uint32_t state_doubles_per_env() const { return plugin_->state_doubles_per_env; }
  double* state_of(uint32_t env) { return state.data() + static_cast<size_t>(plugin_->state_doubles_per_env) * env; }
  float* observation_of(uint32_t env) {
    return observation.data() + static_cast<size_t>(setup_.observation_size) * env;
  }

  // --- host-owned buffers, one row per environment ---------------------------------
  std::vector<double> time_s, fire_time_s, expected_shot_time_s, shot_time_s;
  std::vector<double> position_m, velocity_m_s, attitude_wxyz, body_rate_rad_s, rotor_speed_rad_s, command;
  std::vector<float> observation;
  std::vector<double> force_body_n, torque_body_nm, trigger, rotor_speed_cmd_rad_s;
  std::vector<double> shot_impulse_body_n_s, shot_duration_s;  // [3], [1]: privileged facts
  std::vector<float> action;
  std::vector<double> state;
  std::vector<uint64_t> rng;

 private:
  static recoil_setup paper_airframe_setup() {
    recoil_setup s{};
    s.struct_size = sizeof(recoil_setup);
    s.mass_kg = 3.1;
    s.inertia_kg_m2[0] = 0.039;
    s.inertia_kg_m2[1] = 0.039;
    s.inertia_kg_m2[2] = 0.061;
    s.arm_length_m = 0.28;
    s.thrust_coefficient = 2.5e-5;
    s.yaw_torque_per_thrust_m = 0.02;
    s.max_rotor_speed_rad_s = 800.0;
    s.gravity_m_s2 = 9.81;
    s.policy_dt_s = 0.01;
    s.physics_dt_s = 0.01;
    s.lead_time_s = 0.5;
    s.observation_size = RECOIL_OBS_FRAME_SIZE;
    s.action_size = RECOIL_ACTION_SIZE;
    s.max_collective_thrust_n = 30.0;
    s.max_body_rate_rad_s = 3.0;
    return s;
  }

  // Layout "quad_x" at d = 0.28 m (plugin_abi.h).
  static std::vector<double> quad_x_positions(double arm_length_m) {
    const double a = arm_length_m * std::sqrt(0.5);
    return {a, a, 0, -a, a, 0, -a, -a, 0, a, -a, 0};
  }

  static std::string number_text(double value) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.9g", value);
    return text;
  }

  static std::string last_dl_error() {
    const char* message = dlerror();
    return message ? message : "unknown dl error";
  }

  void* symbol(const char* name) {
    dlerror();
    void* address = dlsym(handle_, name);
    if (!address) fail_loading(std::string("missing symbol ") + name + ": " + last_dl_error());
    return address;
  }

  // NULL for every field the host does not hand this kind (VecEnv::make_batch, plugin_abi.h).
  void keep_own_fields(recoil_batch& view) const {
    const recoil_plugin_kind kind = plugin_->kind;
    const bool privileged_policy = kind == RECOIL_KIND_POLICY && (plugin_->flags & RECOIL_FLAG_PRIVILEGED);
    if (kind != RECOIL_KIND_TRIGGER && !privileged_policy) view.fire_time_s = view.expected_shot_time_s = nullptr;
    if (kind != RECOIL_KIND_DISTURBANCE && !privileged_policy) {
      view.shot_time_s = nullptr;
      view.shot_impulse_body_n_s = nullptr;
      view.shot_duration_s = nullptr;
    }
    if (kind != RECOIL_KIND_DISTURBANCE) view.force_body_n = view.torque_body_nm = nullptr;
    if (kind != RECOIL_KIND_TRIGGER) view.trigger = nullptr;
    if (kind != RECOIL_KIND_CONTROLLER) view.rotor_speed_cmd_rad_s = nullptr;
    if (kind != RECOIL_KIND_POLICY) view.action = nullptr;
  }

  // The host's words (PluginLibrary): an ABI 1 plugin is pointed at the migration guide.
  std::string abi_refusal(uint32_t version, const char* what) const {
    if (version == 1)
      return std::string(what) + " built for plugin ABI 1; this recoil uses ABI " + std::to_string(RECOIL_ABI_VERSION) +
             ". Rebuild it against this SDK; the changes are in docs/plugins.md, section \"Migrating from ABI 1 to ABI 2\"";
    return std::string(what) + " ABI version " + std::to_string(version) + ", host ABI version " +
           std::to_string(RECOIL_ABI_VERSION) + "; rebuild the plugin against this SDK";
  }

  [[noreturn]] void fail_loading(const std::string& message) {
    if (handle_) dlclose(handle_);
    handle_ = nullptr;
    throw std::runtime_error("plugin '" + source_ + "' refused: " + message);
  }

  void check_descriptor() {
    if (plugin_->abi_version != RECOIL_ABI_VERSION) fail_loading(abi_refusal(plugin_->abi_version, "descriptor"));
    if (plugin_->struct_size != sizeof(recoil_plugin))
      fail_loading("descriptor struct_size " + std::to_string(plugin_->struct_size) + ", host expects " +
                   std::to_string(sizeof(recoil_plugin)));
    if (plugin_->kind < RECOIL_KIND_DISTURBANCE || plugin_->kind > RECOIL_KIND_POLICY)
      fail_loading("unknown kind " + std::to_string(static_cast<int>(plugin_->kind)));
    if (!plugin_->name || !plugin_->create || !plugin_->destroy || !plugin_->reset || !plugin_->step)
      fail_loading("descriptor lacks a name or a function");
    if (plugin_->config_key_count > 0 && !plugin_->config_keys) fail_loading("config_keys is NULL");
  }

  void allocate_buffers() {
    const size_t n = num_envs_;
    const double never = std::numeric_limits<double>::infinity();
    time_s.assign(n, 0.0);
    fire_time_s.assign(n, never);
    expected_shot_time_s.assign(n, never);
    shot_time_s.assign(n, never);
    position_m.assign(3 * n, 0.0);
    velocity_m_s.assign(3 * n, 0.0);
    attitude_wxyz.assign(4 * n, 0.0);
    for (size_t i = 0; i < n; ++i) attitude_wxyz[4 * i] = 1.0;
    body_rate_rad_s.assign(3 * n, 0.0);
    command.assign(4 * n, 0.0);
    force_body_n.assign(3 * n, 0.0);
    torque_body_nm.assign(3 * n, 0.0);
    trigger.assign(n, 0.0);
    shot_impulse_body_n_s.assign(3 * n, 0.0);
    shot_duration_s.assign(n, 0.0);
    state.assign(n * plugin_->state_doubles_per_env, 0.0);
    rng.assign(n, 0);
    seed_rng(kDefaultSeed);
    setup_ = paper_airframe_setup();
    setup_.num_envs = num_envs_;
    set_rotors(quad_x_positions(setup_.arm_length_m), {1, -1, 1, -1});
  }

  // observation and action follow setup(), which the test may change before create().
  void resize_setup_dependent_buffers() {
    const size_t n = num_envs_;
    const size_t observation_size = setup_.observation_size;
    if (observation.size() != n * observation_size) {
      observation.assign(n * observation_size, 0.0f);
      for (size_t offset = 0; offset + RECOIL_OBS_FRAME_SIZE <= observation.size(); offset += RECOIL_OBS_FRAME_SIZE)
        for (size_t k = 0; k < 3; ++k) observation[offset + 6 + 4 * k] = 1.0f;  // R = identity
    }
    if (action.size() != n * setup_.action_size) action.assign(n * setup_.action_size, 0.0f);
    if (rotor_speed_rad_s.size() != n * setup_.rotor_count) {
      rotor_speed_rad_s.assign(n * setup_.rotor_count, 0.0);
      rotor_speed_cmd_rad_s.assign(n * setup_.rotor_count, 0.0);
    }
  }

  const recoil_config_key* find_key(const std::string& name) const {
    for (uint32_t i = 0; i < plugin_->config_key_count; ++i)
      if (name == plugin_->config_keys[i].name) return &plugin_->config_keys[i];
    return nullptr;
  }

  std::string declared_key_names() const {
    std::string names;
    for (uint32_t i = 0; i < plugin_->config_key_count; ++i)
      names += std::string(i ? ", " : "") + plugin_->config_keys[i].name;
    return names.empty() ? "none" : names;
  }

  void resolve_config() {
    for (const auto& [name, value] : numbers_) {
      const recoil_config_key* key = find_key(name);
      if (!key) fail("unknown config key '" + name + "' (declared: " + declared_key_names() + ")");
      if (key->type == RECOIL_VALUE_STRING) fail("config key '" + name + "' is a string: use set_text()");
    }
    for (const auto& [name, value] : texts_) {
      const recoil_config_key* key = find_key(name);
      if (!key) fail("unknown config key '" + name + "' (declared: " + declared_key_names() + ")");
      if (key->type != RECOIL_VALUE_STRING) fail("config key '" + name + "' is not a string: use set()");
    }
    resolved_numbers_.assign(plugin_->config_key_count, std::numeric_limits<double>::quiet_NaN());
    resolved_texts_.assign(plugin_->config_key_count, std::string());
    resolved_text_pointers_.assign(plugin_->config_key_count, nullptr);
    for (uint32_t i = 0; i < plugin_->config_key_count; ++i) {
      const recoil_config_key& key = plugin_->config_keys[i];
      const std::string name = key.name;
      if (key.type == RECOIL_VALUE_STRING) {
        const auto given = texts_.find(name);
        resolved_texts_[i] = given != texts_.end() ? given->second : (key.default_text ? key.default_text : "");
        continue;
      }
      const auto given = numbers_.find(name);
      const double value = given != numbers_.end() ? given->second : key.default_number;
      check_number(key, value);
      resolved_numbers_[i] = value;
    }
    // Pointers after all strings are in place (the vector no longer reallocates).
    for (uint32_t i = 0; i < plugin_->config_key_count; ++i)
      if (plugin_->config_keys[i].type == RECOIL_VALUE_STRING) resolved_text_pointers_[i] = resolved_texts_[i].c_str();
  }

  void check_number(const recoil_config_key& key, double value) {
    const std::string name = key.name;
    switch (key.type) {
      case RECOIL_VALUE_BOOLEAN:
        if (value != 0.0 && value != 1.0) fail("config key '" + name + "' is a boolean: set 0 or 1");
        return;
      case RECOIL_VALUE_INTEGER:
        if (!std::isfinite(value) || value != std::floor(value)) fail("config key '" + name + "' must be an integer");
        [[fallthrough]];
      case RECOIL_VALUE_NUMBER:
        if (!std::isfinite(value) || value < key.min_value || value > key.max_value)
          fail("config key '" + name + "' = " + number_text(value) + " is outside [" + number_text(key.min_value) +
               ", " + number_text(key.max_value) + "]");
        return;
      case RECOIL_VALUE_STRING:
        return;
    }
    fail("config key '" + name + "' has an unknown type");
  }

  void poison_outputs(uint32_t first_env, uint32_t count) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto poison = [&](auto& buffer, size_t width) {
      using Value = typename std::decay_t<decltype(buffer)>::value_type;
      std::fill(buffer.begin() + width * first_env, buffer.begin() + width * (first_env + count),
                static_cast<Value>(nan));
    };
    switch (plugin_->kind) {
      case RECOIL_KIND_DISTURBANCE:
        poison(force_body_n, 3);
        poison(torque_body_nm, 3);
        break;
      case RECOIL_KIND_TRIGGER:
        poison(trigger, 1);
        break;
      case RECOIL_KIND_CONTROLLER:
        poison(rotor_speed_cmd_rad_s, setup_.rotor_count);
        break;
      case RECOIL_KIND_POLICY:
        poison(action, setup_.action_size);
        break;
    }
  }

  void require_instance(const char* what) {
    if (!instance_) throw std::logic_error(std::string("PluginFixture::") + what + " before create()");
  }

  [[noreturn]] void fail(const std::string& message) {
    throw std::runtime_error("plugin '" + std::string(plugin_->name) + "' (" + source_ + "): " + message);
  }

  void destroy_instance() {
    if (instance_) plugin_->destroy(instance_);
    instance_ = nullptr;
  }

  uint32_t num_envs_;
  std::string source_;
  void* handle_ = nullptr;
  const recoil_plugin* plugin_ = nullptr;
  void* instance_ = nullptr;
  recoil_setup setup_{};
  std::vector<double> rotor_position_m_, rotor_spin_;  // setup_'s rotor arrays
  std::map<std::string, double> numbers_;
  std::map<std::string, std::string> texts_;
  std::vector<double> resolved_numbers_;
  std::vector<std::string> resolved_texts_;
  std::vector<const char*> resolved_text_pointers_;
};

}  // namespace recoil::testing
