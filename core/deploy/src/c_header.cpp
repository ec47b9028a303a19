// recoil_policy.h: the entry point, the observation and action it speaks, and
// what the policy was trained for (airframe, rate loop, warning, latency,
// initial-state ranges), each as a named constant with its unit.
#include <cctype>
#include <cmath>
#include <sstream>

#include "c_text.hpp"
#include "recoil/deploy/c_export.hpp"

namespace recoil::deploy {

using namespace c_text;

namespace {

std::string macro_suffix(const std::string& key) {
  std::string name = key;
  for (char& ch : name) ch = std::isalnum(static_cast<unsigned char>(ch)) ? static_cast<char>(std::toupper(ch)) : '_';
  return name;
}

// A plugin's doc line in plain ASCII, for any C toolchain ("rad/s²" -> "rad/s^2").
std::string ascii(std::string text) {
  for (size_t at = text.find("\u00b2"); at != std::string::npos; at = text.find("\u00b2", at)) text.replace(at, 2, "^2");
  return text;
}

// -v, but 0 for 0 (no "-0" in a table).
double negated(double v) { return v == 0.0 ? 0.0 : -v; }

// "/* doc */\n#define NAME value\n"
void define(std::ostream& h, const std::string& doc, const std::string& name, const std::string& value) {
  if (!doc.empty()) h << "/* " << comment_safe(ascii(doc)) << " */\n";
  h << "#define " << name << " " << value << "\n";
}

void define_number(std::ostream& h, const std::string& doc, const std::string& name, double value) {
  define(h, doc, name, c_double_literal(value));
}

void define_axes(std::ostream& h, const std::string& doc, const std::string& prefix, const char* const axes[3],
                 const std::string& unit, const std::array<double, 3>& values) {
  h << "/* " << comment_safe(doc) << " */\n";
  for (int k = 0; k < 3; ++k)
    h << "#define " << prefix << axes[k] << unit << " " << c_double_literal(values[k]) << "\n";
}

std::string range_text(const std::array<double, 2>& range) {
  std::ostringstream text;  // (a stream: GCC 12 warns falsely on "literal" + string)
  text << "[" << number(range[0]) << ", " << number(range[1]) << "]";
  return text.str();
}

// What the policy file itself records of its training (with or without the scenario).
std::string recorded_conditions(const DensePolicy& p) {
  std::string text = p.trigger_plugin.empty() ? "trigger: not recorded (a file written before recoil recorded it)"
                                              : "trigger '" + p.trigger_plugin + "'";
  if (!p.trigger_plugin.empty()) {
    std::string config = p.trigger_config_toml;
    while (!config.empty() && config.back() == '\n') config.pop_back();
    for (size_t at = config.find('\n'); at != std::string::npos; at = config.find('\n', at)) config.replace(at, 1, "; ");
    text += config.empty() ? " (no configuration keys)" : " configured {" + config + "}";
  }
  text += p.disturbance_plugin.empty() ? "; disturbance: not recorded" : "; disturbance '" + p.disturbance_plugin + "'";
  return comment_safe(text);
}

void write_not_recorded(std::ostream& h, const DensePolicy& p) {
  const std::string file = comment_safe(file_name_of(p.source_file));
  h << "/* ---- What the policy was trained for ------------------------------------\n"
    << " * NOT RECORDED in " << file << ": the airframe (mass, hover thrust, rotor layout,\n"
    << " * thrust and torque coefficients, maximum rotor speed), the rate loop and its\n"
    << " * gains, the lead time T_t of the warning, the action latency, the initial-state\n"
    << " * ranges and the observation noise of its training. A policy file keeps only the\n"
    << " * observation, the action scaling, the policy rate, the trigger and the disturbance.\n"
    << " * Re-export with the scenario it was trained in (\"Trained on\" above names it) and\n"
    << " * the --set overrides of that training:\n"
    << " *   recoil export " << file << " --scenario TRAINING_SCENARIO.toml [--set KEY=VALUE ...]\n"
    << " * Their constants are left undefined here, so code that needs them fails to\n"
    << " * compile instead of flying with a guess.\n"
    << " * Recorded in the policy file: " << recorded_conditions(p) << ".\n"
    << " */\n"
    << "#define RECOIL_TRAINING_SCENARIO_RECORDED 0\n\n";
}

void write_airframe(std::ostream& h, const TrainingSetup& t) {
  h << "/* -- Airframe: the nominal one, which the rate loop was built for (body frame FLU). -- */\n";
  define_number(h, "Mass, kg.", "RECOIL_AIRFRAME_MASS_KG", t.mass_kg);
  define_number(h, "Gravity, m/s^2.", "RECOIL_AIRFRAME_GRAVITY_M_S2", t.gravity_m_s2);
  define_number(h, "Hover thrust m g, N: the rate loop adds action[0] * RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N to it.",
                "RECOIL_AIRFRAME_HOVER_THRUST_N", t.hover_thrust_n());
  static const char* const xyz[3] = {"X", "Y", "Z"};
  define_axes(h, "Principal moments of inertia about body x, y, z, kg m^2.", "RECOIL_AIRFRAME_INERTIA_", xyz, "_KG_M2",
              t.inertia_kg_m2);
  const uint32_t n = t.rotor_count();
  h << "/* Rotors (layout \"" << comment_safe(t.rotor_layout) << "\"): rotor i at RECOIL_ROTOR_POSITIONS_M[i] = (x, y, z)\n"
    << " * in body FLU, m, spinning RECOIL_ROTOR_SPINS[i]: +1 means its reaction torque on the\n"
    << " * airframe is +c_q * thrust about body z (up), i.e. the rotor turns clockwise seen from\n"
    << " * above; -1 counter-clockwise. Both are initialisers, for double [RECOIL_ROTOR_COUNT][3]\n"
    << " * and double [RECOIL_ROTOR_COUNT]. In PX4's FRD body, rotor i is at (x, -y, -z):\n";
  for (uint32_t i = 0; i < n; ++i) {
    const double* r = &t.rotor_position_m[3 * i];
    h << " *   rotor " << i << ": FLU (" << number(r[0]) << ", " << number(r[1]) << ", " << number(r[2]) << "), FRD ("
      << number(r[0]) << ", " << number(negated(r[1])) << ", " << number(negated(r[2])) << "), spin " << number(t.rotor_spin[i]) << "\n";
  }
  h << " */\n"
    << "#define RECOIL_ROTOR_COUNT " << n << "\n"
    << "#define RECOIL_ROTOR_POSITIONS_M {";
  for (uint32_t i = 0; i < n; ++i) {
    const double* r = &t.rotor_position_m[3 * i];
    h << (i ? ", " : " ") << "{" << c_double_literal(r[0]) << ", " << c_double_literal(r[1]) << ", "
      << c_double_literal(r[2]) << "}";
  }
  h << " }\n#define RECOIL_ROTOR_SPINS {";
  for (uint32_t i = 0; i < n; ++i) h << (i ? ", " : " ") << c_double_literal(t.rotor_spin[i]);
  h << " }\n";
  define_number(h, "Thrust coefficient c_f: rotor thrust = c_f * Omega^2, N per (rad/s)^2.",
                "RECOIL_ROTOR_THRUST_COEFFICIENT", t.thrust_coefficient);
  define_number(h, "Yaw torque per thrust c_q: rotor yaw reaction torque = spin * c_q * thrust, m.",
                "RECOIL_ROTOR_YAW_TORQUE_PER_THRUST_M", t.yaw_torque_per_thrust_m);
  define_number(h, "Maximum rotor speed Omega_max, rad/s.", "RECOIL_ROTOR_MAX_SPEED_RAD_S", t.max_rotor_speed_rad_s);
  define_number(h, "Maximum rotor thrust c_f * Omega_max^2, N.", "RECOIL_ROTOR_MAX_THRUST_N", t.max_rotor_thrust_n());
  define_number(h, "First-order rotor lag of the nominal airframe, s (0: ideal rotors).", "RECOIL_ROTOR_TIME_CONSTANT_S",
                t.rotor_time_constant_s);
  h << "/* Drawn per training episode around it (the rate loop kept the nominal values): mass x "
    << range_text(t.mass_scale) << ",\n * inertia x " << range_text(t.inertia_scale) << ", c_f x "
    << range_text(t.thrust_coefficient_scale) << ", extra rotor lag " << range_text(t.extra_rotor_time_constant_s)
    << " s. */\n\n";
}

void write_rate_loop(std::ostream& h, const TrainingSetup& t) {
  h << "/* -- Rate loop: controller '" << comment_safe(t.controller.name) << "' ("
    << comment_safe(ascii(t.controller.summary)) << "),\n"
    << " * run every RECOIL_RATE_LOOP_DT_S = policy step / " << t.physics_substeps
    << " physics sub-steps. Its configuration as trained, defaults filled in. -- */\n";
  define_number(h, "Rate-loop period, s.", "RECOIL_RATE_LOOP_DT_S", t.rate_loop_dt_s());
  for (const PluginSetting& s : t.controller.settings) {
    if (s.is_number) define_number(h, s.doc, "RECOIL_RATE_LOOP_" + macro_suffix(s.key), s.number);
    else h << "/* " << comment_safe(s.key + " = \"" + s.text + "\": " + s.doc) << " */\n";
  }
  h << "\n";
}

void write_warning(std::ostream& h, const TrainingSetup& t) {
  h << "/* -- Warning: trigger '" << comment_safe(t.trigger.name) << "' (" << comment_safe(t.trigger.summary)
    << "),\n * the signal o_t (observation entry RECOIL_POLICY_OBS_TRIGGER) from the operator's press of fire.";
  if (!t.shot_enabled) h << "\n * No shot was fired in training.";
  h << " -- */\n";
  for (const PluginSetting& s : t.trigger.settings) {
    if (s.is_number) define_number(h, s.doc, "RECOIL_TRIGGER_" + macro_suffix(s.key), s.number);
    else h << "/* " << comment_safe(s.key + " = \"" + s.text + "\": " + s.doc) << " */\n";
  }
  define_number(h, "Lead time T_t: the expected shot comes T_t after the press of fire, s.", "RECOIL_LEAD_TIME_S",
                t.lead_time_s);
  define_number(h, "Jitter: the shot lands T_t - delta after the press, delta ~ U(-jitter, jitter), s.",
                "RECOIL_LEAD_JITTER_S", t.jitter_s);
  define_number(h, "Lead error beyond the jitter, U(min, max) per episode, s: lower bound.", "RECOIL_LEAD_ERROR_MIN_S",
                t.lead_error_s[0]);
  define_number(h, "Lead error: upper bound, s.", "RECOIL_LEAD_ERROR_MAX_S", t.lead_error_s[1]);
  define_number(h, "Share of episodes with a warning and no shot.", "RECOIL_FALSE_ALARM_PROBABILITY",
                t.false_alarm_probability);
  define_number(h, "Share of episodes with a shot and no warning.", "RECOIL_UNANNOUNCED_PROBABILITY",
                t.unannounced_probability);
  h << "/* Fire pressed at U(" << number(t.fire_time_min_s) << ", " << number(t.fire_time_max_s)
    << ") s into each episode; disturbance '" << comment_safe(t.disturbance_names) << "'. */\n\n";
}

void write_action_and_ranges(std::ostream& h, const TrainingSetup& t) {
  h << "/* -- Action: scaling above (RECOIL_POLICY_MAX_*); the rest of the rate loop's command. -- */\n";
  define_number(h, "Yaw-rate set point in training (not the policy's), rad/s, body z (FLU).",
                "RECOIL_ACTION_YAW_RATE_RAD_S", t.yaw_rate_rad_s);
  define(h, "The action reached the rate loop k policy steps late, k ~ U{min..max} per episode: min.",
         "RECOIL_ACTION_LATENCY_MIN_STEPS", std::to_string(t.latency_min_steps));
  define(h, "Latency, max, policy steps.", "RECOIL_ACTION_LATENCY_MAX_STEPS", std::to_string(t.latency_max_steps));
  h << "\n/* -- The states it was trained from: each episode started uniformly within +- these\n"
    << " * half-ranges around hover at the set point (world frame, z up; attitude as roll,\n"
    << " * pitch, yaw about x, y, z). Outside them the policy has not been trained. -- */\n";
  static const char* const xyz[3] = {"X", "Y", "Z"};
  static const char* const rpy[3] = {"ROLL", "PITCH", "YAW"};
  define_axes(h, "Position error, m.", "RECOIL_TRAINED_INITIAL_POSITION_", xyz, "_M", t.initial_position_m);
  define_axes(h, "Velocity, m/s.", "RECOIL_TRAINED_INITIAL_VELOCITY_", xyz, "_M_S", t.initial_velocity_m_s);
  define_axes(h, "Attitude, rad.", "RECOIL_TRAINED_INITIAL_", rpy, "_RAD", t.initial_attitude_rad);
  define_axes(h, "Body rate, rad/s.", "RECOIL_TRAINED_INITIAL_BODY_RATE_", xyz, "_RAD_S", t.initial_body_rate_rad_s);
  h << "/* Observation noise in training, Gaussian sigma (0: none). */\n";
  define_number(h, "", "RECOIL_TRAINED_POSITION_NOISE_M", t.position_noise_m);
  define_number(h, "", "RECOIL_TRAINED_VELOCITY_NOISE_M_S", t.velocity_noise_m_s);
  define_number(h, "", "RECOIL_TRAINED_ATTITUDE_NOISE", t.attitude_noise);
  define_number(h, "", "RECOIL_TRAINED_BODY_RATE_NOISE_RAD_S", t.body_rate_noise_rad_s);
  h << "\n";
}

void write_training(std::ostream& h, const DensePolicy& p, const TrainingSetup& t) {
  std::string overrides;
  for (const std::string& o : t.overrides) overrides += " --set " + o;
  h << "/* ---- What the policy was trained for ------------------------------------\n"
    << " * From the scenario " << comment_safe(t.scenario_file) << " ('" << comment_safe(t.scenario_name) << "')"
    << (overrides.empty() ? ", no --set overrides" : ", with" + comment_safe(overrides)) << ",\n"
    << " * as given to `recoil export --scenario`. The policy file does not record these\n"
    << " * values; export checked the scenario against what it does record (history,\n"
    << " * policy rate, action scaling, " << recorded_conditions(p) << ").\n"
    << " * A value its training changed by --set must be given to export again.\n"
    << " */\n"
    << "#define RECOIL_TRAINING_SCENARIO_RECORDED 1\n\n";
  write_airframe(h, t);
  write_rate_loop(h, t);
  write_warning(h, t);
  write_action_and_ranges(h, t);
}

void write_introduction(std::ostream& h, const DensePolicy& p) {
  const double rate_hz = 1.0 / p.policy_dt_s;
  const int64_t frames = p.history_steps + 1;
  h << "/* recoil_policy.h: a trained recoil policy as plain C99 (no allocation, no\n"
    << " * dependency beyond <math.h>, no state between calls).\n"
    << " *\n"
    << " * Generated by `recoil export` from " << comment_safe(file_name_of(p.source_file))
    << "; re-export rather than edit.\n"
    << " * Trained on: " << comment_safe(p.trained_on) << "\n"
    << " * Network: " << network_shape(p) << ", " << activation_name(p.activation)
    << " after each hidden layer, " << parameter_count(p) << " float32 parameters.\n"
    << " *\n"
    << " * Call recoil_policy_act() once per policy step, every RECOIL_POLICY_DT_S = " << number(p.policy_dt_s)
    << " s (" << number(rate_hz) << " Hz),\n"
    << " * with the state measured at the start of the step; apply the action until the next call.\n"
    << " *\n"
    << " * observation[RECOIL_POLICY_OBS_SIZE = " << p.observation_size << "]: " << frames << " frame"
    << (frames > 1 ? "s" : "") << " of RECOIL_POLICY_FRAME_SIZE = 19 floats";
  if (frames > 1)
    h << ", frame 0 the current step, frame k the\n"
      << " * step k * " << number(p.policy_dt_s) << " s earlier (history_steps = " << p.history_steps
      << "). Frame f starts at observation[19 f]; at the\n"
      << " * first step of a flight every frame holds the current one.\n";
  else
    h << " (history_steps = 0).\n";
  h << " *   [0..2]   e_p = position - set point, world frame, m            (RECOIL_POLICY_OBS_POSITION_ERROR)\n"
    << " *   [3..5]   velocity, world frame, m/s                            (RECOIL_POLICY_OBS_VELOCITY)\n"
    << " *   [6..14]  R, the attitude as the rotation body -> world, row-major (RECOIL_POLICY_OBS_ROTATION):\n"
    << " *            R00 R01 R02 R10 R11 R12 R20 R21 R22 (column j = body axis j in world)\n"
    << " *   [15..17] body rate about body x, y, z, rad/s                   (RECOIL_POLICY_OBS_BODY_RATE)\n";
  if (p.observes_trigger)
    h << " *   [18]     o_t, the trigger warning                               (RECOIL_POLICY_OBS_TRIGGER):\n"
      << " *            as the trigger named under \"Trained on\" gives it (recoil's \"pulse\": 1 from\n"
      << " *            the operator's press of fire until the expected shot, T_t later, else 0)\n";
  else
    h << " *   [18]     o_t, ignored                                           (RECOIL_POLICY_OBS_TRIGGER):\n"
      << " *            this policy was trained without a trigger; the export multiplies it\n"
      << " *            by 0, so any finite value may be passed\n";
  h << " *   Frames: world z up (x, y horizontal, fixed to the ground; x along the heading at\n"
    << " *   the set point); body x forward along the cannon, y left, z up (recoil's FLU / ENU-like\n"
    << " *   convention: convert from PX4's NED / FRD with T = diag(1, -1, -1)). SI units: m, m/s,\n"
    << " *   rad, rad/s, N, s. Quaternions (PX4's vehicle_attitude.q, the PX4 module's helper) are\n"
    << " *   Hamilton, scalar first (w, x, y, z), rotating body -> world; the policy itself reads R.\n"
    << " *\n"
    << " * action[RECOIL_POLICY_ACTION_SIZE = 3], each clamped to [-1, 1]:\n"
    << " *   action[0] * RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N (" << number(p.max_collective_thrust_n)
    << " N) = f_a, collective thrust\n"
    << " *             along body z in N, ADDED to the hover thrust m g (RECOIL_AIRFRAME_HOVER_THRUST_N)\n"
    << " *   action[1] * RECOIL_POLICY_MAX_BODY_RATE_RAD_S (" << number(p.max_body_rate_rad_s)
    << " rad/s) = body-rate set point about body x, rad/s\n"
    << " *   action[2] * RECOIL_POLICY_MAX_BODY_RATE_RAD_S = body-rate set point about body y, rad/s\n"
    << " *   The yaw-rate set point is not the policy's (RECOIL_ACTION_YAW_RATE_RAD_S in training).\n"
    << " *   A body-rate loop turns the set points into rotor commands (RECOIL_RATE_LOOP_* below).\n"
    << " *\n";
  if (p.normalize_observation)
    h << " * Inside: the observation normaliser the policy was trained with,\n"
      << " * z = clamp((o - mean) / sqrt(var + 1e-5), +-" << number(p.clip)
      << "), then the mean action of the actor.\n";
  else
    h << " * Inside: the actor reads the raw observation (trained without a normaliser).\n";
  h << " */\n";
}

}  // namespace

std::string c_header(const DensePolicy& p, const TrainingSetup* training) {
  std::ostringstream h;
  write_introduction(h, p);
  h << "#ifndef RECOIL_POLICY_H\n"
    << "#define RECOIL_POLICY_H\n\n"
    << "#define RECOIL_POLICY_OBS_SIZE " << p.observation_size << "\n"
    << "#define RECOIL_POLICY_ACTION_SIZE 3\n"
    << "#define RECOIL_POLICY_HISTORY_STEPS " << p.history_steps << "\n"
    << "#define RECOIL_POLICY_OBSERVES_TRIGGER " << (p.observes_trigger ? 1 : 0) << "\n"
    << "#define RECOIL_POLICY_DT_S " << c_double_literal(p.policy_dt_s) << "\n"
    << "#define RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N " << c_double_literal(p.max_collective_thrust_n) << "\n"
    << "#define RECOIL_POLICY_MAX_BODY_RATE_RAD_S " << c_double_literal(p.max_body_rate_rad_s) << "\n\n"
    << "/* The observation layout: one frame, and where each quantity starts in it. */\n"
    << "#define RECOIL_POLICY_FRAME_SIZE 19\n"
    << "#define RECOIL_POLICY_OBS_POSITION_ERROR 0\n"
    << "#define RECOIL_POLICY_OBS_VELOCITY 3\n"
    << "#define RECOIL_POLICY_OBS_ROTATION 6\n"
    << "#define RECOIL_POLICY_OBS_BODY_RATE 15\n"
    << "#define RECOIL_POLICY_OBS_TRIGGER 18\n"
    << "/* 1: the normaliser above is applied inside recoil_policy_act(); pass raw values. */\n"
    << "#define RECOIL_POLICY_NORMALIZES_OBSERVATION " << (p.normalize_observation ? 1 : 0) << "\n";
  if (std::isfinite(p.clip))
    h << "/* Bound of each normalised entry, in standard deviations of the training's observations. */\n"
      << "#define RECOIL_POLICY_OBSERVATION_CLIP " << c_double_literal(p.clip) << "\n";
  h << "\n";
  if (training) write_training(h, p, *training);
  else write_not_recorded(h, p);
  h << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "/* Reentrant: no state, no allocation; its buffers (" << 4 * (p.observation_size + 2 * widest_layer(p))
    << " bytes) live on the stack. */\n"
    << "void recoil_policy_act(const float observation[RECOIL_POLICY_OBS_SIZE],\n"
    << "                       float action[RECOIL_POLICY_ACTION_SIZE]);\n\n"
    << "#ifdef __cplusplus\n}\n#endif\n\n"
    << "#endif /* RECOIL_POLICY_H */\n";
  return h.str();
}

}  // namespace recoil::deploy
