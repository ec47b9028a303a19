// A scenario: everything one simulation needs, read from a TOML file with
// optional `--set key=value` overrides. Choices marked (ours) in docs/model.md have
// their defaults here and are documented in docs/scenarios.md.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/airframe_params.hpp"

namespace recoil {

// A closed interval [min, max] a value is drawn from, uniformly, per episode.
struct DrawRange {
  double min = 0, max = 0;
  bool fixed() const { return min == max; }
};

struct TimingParams {
  double policy_dt_s = 0.01;       // policy acts at 100 Hz
  uint32_t physics_substeps = 1;   // physics and rate controller run substeps × faster
  uint32_t episode_steps = 1000;   // 10 s episodes
  double physics_dt_s() const { return policy_dt_s / physics_substeps; }
};

struct ActionParams {
  double max_collective_thrust_n = 30.0;  // action[0] = ±1 → ±30 N around hover (ours)
  double max_body_rate_rad_s = 3.0;       // action[1..2] = ±1 → ±3 rad/s (ours)
  double yaw_rate_rad_s = 0.0;            // the mission planner's yaw-rate reference
  // The policy's action reaches the controller k policy steps late, k drawn
  // per episode uniformly from the integers latency_min_steps … latency_max_steps;
  // before step k of an episode the controller gets the zero action (hover).
  uint32_t latency_min_steps = 0, latency_max_steps = 0;

  // What a clamped action a in [−1, 1]^3 commands: the collective thrust
  // a[0] · max_collective_thrust_n (N, added to m g) and the body rates about
  // x and y, a[1..2] · max_body_rate_rad_s (rad/s). In double, as the
  // controller gets them.
  double thrust_command_n(float a0) const { return a0 * max_collective_thrust_n; }
  double body_rate_command_rad_s(float a) const { return a * max_body_rate_rad_s; }
};

struct ObservationParams {
  uint32_t history_steps = 0;  // H: previous frames appended to the current one
  // The history's frames are this many steps apart (no file key). The SITL
  // route steps at the physics rate and sets it to the scenario's
  // physics_substeps, so that a policy acting every that many steps still
  // reads frames one policy step apart, as it was trained.
  uint32_t history_every_steps = 1;
  double position_noise_m = 0, velocity_noise_m_s = 0, attitude_noise = 0, body_rate_noise_rad_s = 0;  // Gaussian σ
};

// Uniform half-ranges of the initial state around hover at the set point.
struct InitialStateParams {
  std::array<double, 3> position_m = {0, 0, 0};
  std::array<double, 3> velocity_m_s = {0, 0, 0};
  std::array<double, 3> attitude_rad = {0, 0, 0};  // roll, pitch, yaw
  std::array<double, 3> body_rate_rad_s = {0, 0, 0};
};

// When the operator presses fire and when the shot lands (docs/model.md §3).
struct ShotParams {
  bool enabled = true;
  double fire_time_min_s = 2.0;   // fire uniformly in [min, max] s after episode start (ours)
  double fire_time_max_s = 6.0;
  double lead_time_s = 0.5;       // T_t
  double jitter_s = 0.05;         // δ ~ U(−jitter, jitter); the shot lands at fire + T_t − δ
  // Faults, drawn per episode (off by default). With one uniform u: u < false_alarm_probability:
  // the warning runs and no shot lands; then, for the next unannounced_probability of u:
  // a shot lands with no warning. The real lead differs from the announced T_t by
  // lead_error_s ~ U(min, max), beyond δ: the shot lands at fire + T_t − δ + lead_error.
  double false_alarm_probability = 0;
  double unannounced_probability = 0;
  DrawRange lead_error_s{0, 0};
  // A mission of several announced shots (docs/scenarios.md, "Several shots"):
  // the count drawn uniformly in [shots_min, shots_max] per episode; shot k ≥ 1
  // is fired gap_k ~ U(gap_min_s, gap_max_s) after shot k − 1, with its own
  // warning, jitter, fault and lead error. One shot (the default) draws what
  // the single shot always drew.
  uint32_t shots_min = 1, shots_max = 1;
  double gap_min_s = 0.8, gap_max_s = 0.8;
};

// The most shots a mission may have ([shot] shots_max).
inline constexpr uint32_t kMaxMissionShots = 5;

// A water tank that drains at every shot (docs/model.md §2, "The tank"): the
// water that leaves is the shot's impulse over the jet speed, |F| dt / v_jet
// per sub-step. airframe.mass_kg is the take-off mass with a full tank; the
// controller and the policy keep it as the nominal mass while the real mass
// drops. The tank sits at the centre of mass: its water adds no inertia.
struct PayloadParams {
  double water_mass_kg = 0.0;   // 0: no tank
  double jet_speed_m_s = 110.0;
};

// The real airframe of each episode, drawn per episode around [airframe]:
// mass, inertia (all three axes by one factor) and thrust coefficient scaled,
// and a rotor lag added to airframe.rotor_time_constant_s. The controller and
// the policy keep the nominal airframe: a model error they must live with.
struct VariationParams {
  DrawRange mass_scale{1, 1}, inertia_scale{1, 1}, thrust_coefficient_scale{1, 1};
  DrawRange extra_rotor_time_constant_s{0, 0};
};

struct RewardParams {
  double alpha_per_m = 0.5;     // r_j = max(0, 1 − α |e_j|) (ours)
  double effort_weight = 0.05;  // k_u (ours)
  // k_e (ours, 0 = the paper's reward): r −= k_e ‖e_p‖². The paper's r_e
  // grows sub-linearly with the error, so a large excursion after a shot costs
  // little more than a small one; this term makes the reward follow the RMSE
  // the evaluation reports.
  double squared_error_weight_per_m2 = 0.0;
  // c_e (ours, 0 = no cap): the squared term stops growing at ‖e_p‖ = c_e,
  // r −= k_e min(‖e_p‖, c_e)². Where excursions of metres happen (bursts,
  // wide initial states) fine-tunings with an uncapped k_e drifted off the set
  // point in height; capped, the term still follows the RMSE near the set
  // point (docs/model.md §4).
  double squared_error_cap_m = 0.0;
  double crash_penalty = 50.0;  // c (ours)
  double max_error_m = 3.0;     // e_m: the episode ends beyond this distance (ours)
  // The aim term (docs/model.md §4), off by default: aim_weight · max(0, 1 − (θ/aim_scale_rad)^aim_exponent),
  // θ the angle between body x and aim.direction, paid on the steps that end
  // within max(aim_window_s, policy_dt/2) of the shot. An exponent above 1
  // pays little for the last degrees near the aim and more for each degree
  // further out, so it weighs the worst episodes' aim over the mean's.
  double aim_weight = 0.0;
  double aim_scale_rad = 0.25;
  double aim_exponent = 1.0;
  double aim_window_s = 0.0;
};

// Where the cannon should point when the shot lands (world frame): the
// target is at the set point + target_distance_m · direction.
struct AimParams {
  std::array<double, 3> direction = {1, 0, 0};  // unit vector; the file's value normalised
  double target_distance_m = 10.0;
};

// A plugin slot: which plugin, and its own configuration table.
struct PluginChoice {
  std::string name_or_path;  // "pulse" or "path/to/trigger_x.so"
  toml::table config;        // the slot's [<slot>.config] table, source lines kept
  std::string location;      // "file:line: slot.plugin", for messages
  std::string slot;          // "trigger", "disturbance" ([disturbance]), "disturbance.1" ([[disturbance]])
  // Where each config key came from ("file:line", "--set"), kept when the
  // choice is copied (a toml++ copy drops source lines).
  std::map<std::string, std::string> config_origins;
};

// scenario.name: one line of text of at most this many bytes (UTF-8).
inline constexpr size_t kMaxScenarioNameBytes = 256;

struct Scenario {
  std::string file;      // as given
  std::string base_dir;  // folder of the file, for relative paths
  // The world file flown (`world = "..."` in the file, or --world), as the
  // reader found it; "" when the file holds its world itself.
  std::string world_file;
  std::string name = "unnamed";
  uint64_t seed = 1;
  uint32_t num_envs = 16;
  uint32_t threads = 0;   // 0 = all cores
  uint32_t episodes = 1;  // rollout: episodes per environment

  AirframeParams airframe;
  TimingParams timing;
  ActionParams action;
  ObservationParams observation;
  InitialStateParams initial;
  ShotParams shot;
  PayloadParams payload;
  VariationParams variation;
  RewardParams reward;
  AimParams aim;

  // Disturbances act together (forces and torques summed): `[[disturbance]]`
  // entries, or one `[disturbance]` table (a list of one). Never empty.
  std::vector<PluginChoice> disturbances;
  PluginChoice trigger, controller, policy;
  std::vector<std::string> plugin_search_path;  // absolute

  toml::table document;  // the file after --set, for sections other commands own ([train], [eval], ...)
  toml::table resolved;  // every value, defaults included: written beside results
  // When the protocol widens the world's cannon ([cannon]) or adds disturbances
  // ([[added_disturbance]]): the resolved scenario without them, the world the
  // protocol flies in (world_of). Empty otherwise.
  toml::table world_alone;
  // Accepted, but probably not what was meant ("file:line: key: ..."); commands print them.
  std::vector<std::string> warnings;

  uint32_t observation_size() const { return 19u * (observation.history_steps + 1u); }
  // The disturbance plugins by name, joined with "+" ("recoil_impulse" for one).
  std::string disturbance_names() const;
};

// One scenario key set to one typed value: a `--set key=value`, a suite
// condition's `set` entry. Parsed from text once, where the text is read
// (the command line, the file), and applied to the document as the value it
// holds, never turned into text again.
struct ScenarioPatch {
  std::string key;     // dotted: "action.max_body_rate_rad_s", "disturbance.1.plugin"; "world": the world
  toml::table holder;  // {v = value}: the value, typed (an integer stays an integer)
  std::string origin = "--set";  // where it came from, for messages: "--set", "robustness.toml:40"
  std::string given;             // as written, "action.max_body_rate_rad_s=6", for reports and command lines
  const toml::node& value() const { return *holder.get("v"); }
};
// "dotted.key=value" → a patch: the value parsed as TOML, taken as a string
// if it is not TOML (a bare word). Throws ScenarioError naming `origin`.
ScenarioPatch parse_scenario_patch(const std::string& assignment, const std::string& origin = "--set");
std::vector<ScenarioPatch> parse_scenario_patches(const std::vector<std::string>& assignments,
                                                  const std::string& origin = "--set");
// A patch of `key` to `value`, typed as given.
ScenarioPatch scenario_patch(const std::string& key, const toml::node& value, const std::string& origin);

// ---- the world (docs/scenarios.md, "The world") ----------------------------
// The world describes the drone and its cannon, apart from any protocol:
// [airframe], [disturbance] / [[disturbance]], [trigger], [controller],
// [action], [payload], timing.policy_dt_s, timing.physics_substeps,
// observation.history_steps and shot.lead_time_s. A scenario names its
// world with `world = "worlds/x.toml"` (relative to the scenario); a
// scenario that names a world holds none of these keys itself (an error
// naming both lines). A world file holds only these keys.
bool is_world_key(const std::string& dotted_key);
// The world a scenario flew, every value resolved: the world sections of
// `scenario.resolved`. A patch of key "world" with this table as its value
// flies another protocol in this world (the training's quality check).
toml::table world_of(const Scenario& scenario);
ScenarioPatch world_patch(const Scenario& scenario, const std::string& origin);
// `--world FILE`: the text of the override that replaces a scenario's world
// by FILE (made absolute, relative to the working folder).
std::string world_override(const std::string& world_file);
// A scenario's text parsed, with its world (its own `world = ...`) merged in:
// the document every override applies to. ScenarioError on bad TOML or a bad world.
toml::table parse_scenario_document(const std::string& text, const std::string& file);

// Reads and checks a scenario. `overrides` are "dotted.key=value" strings; the
// value is parsed as TOML and taken as a string if that fails. Throws
// ScenarioError with every problem found, each "file:line: key: message".
Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides = {});

// The same from TOML text (tests); `file` names it in messages.
Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {});

// The same from a parsed document (a command that reads the file once and
// resolves several variants of it); `file` names it in messages.
Scenario read_scenario_document(toml::table document, const std::string& file,
                                const std::vector<std::string>& overrides = {});

// The same with typed patches, applied in order (a "world" patch first).
// (Named apart: a braced list of strings would also match a vector of patches.)
Scenario load_scenario_with_patches(const std::string& file, const std::vector<ScenarioPatch>& patches);
Scenario parse_scenario_with_patches(const std::string& text, const std::string& file,
                                     const std::vector<ScenarioPatch>& patches);
Scenario read_scenario_document_with_patches(toml::table document, const std::string& file,
                                             const std::vector<ScenarioPatch>& patches);

// Sets one dotted key of a scenario document to `value` (an override),
// creating tables on the way; `disturbance.<i>.…` names an entry of the
// disturbance list, one past the last adds an entry. Problems go to `diagnostics`.
// `origin` names where the value came from ("--set", "--policy-set IT",
// "file.toml:12"): the value carries it as its source, so that every message
// about it names it. Setting <slot>.plugin to another plugin drops the keys
// the file gave the old plugin in [<slot>.config] (docs/scenarios.md).
class Diagnostics;
void set_document_key(toml::table& document, const std::string& path, const toml::node& value, Diagnostics& diagnostics,
                      const std::string& origin = "--set");
// The same for a patch; key "world" replaces the document's world by the
// patch's (a file name, or a world table from world_of).
void apply_scenario_patch(toml::table& document, const ScenarioPatch& patch, Diagnostics& diagnostics);
// The plugin a slot ("disturbance", "trigger", "controller", "policy") flies when the scenario names none.
std::string default_plugin_name(const std::string& slot);
// {v = value} with `origin` as the value's source (toml++ drops a source when it copies a node).
toml::table labelled_value(const toml::node& value, const std::string& origin);

}  // namespace recoil
