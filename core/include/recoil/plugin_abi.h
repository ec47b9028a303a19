/* recoil plugin ABI — the contract between the recoil host and its plugins.
 *
 * Plain C on purpose: no C++ standard-library type crosses the boundary, so a
 * plugin does not have to match the host's compiler, flags or library versions.
 *
 * A plugin is a shared library that exports two C symbols:
 *   uint32_t              recoil_plugin_abi_version(void);  // must return RECOIL_ABI_VERSION
 *   const recoil_plugin*  recoil_plugin_entry(void);        // the descriptor below
 * The host calls the first, and refuses the library on a mismatch, before it
 * reads anything else. It then checks recoil_plugin.struct_size and kind.
 * (recoil/sdk.hpp declares both symbols for a C++ plugin in one macro.)
 *
 * Kinds and what each step reads and writes (all arrays are per environment,
 * row-major, `count` rows; frames: world W is z-up, body B is x forward, z up;
 * N = rotor_count, the airframe's number of rotors, 4..RECOIL_MAX_ROTORS):
 *
 *   DISTURBANCE  reads time_s, shot_time_s, state  writes force_body_n[3], torque_body_nm[3]
 *                Called once per physics sub-step. Must write the force and
 *                torque AVERAGED over [time_s, time_s + dt_s), so the impulse
 *                is exact whatever the step size. Applied at the centre of mass.
 *                A scenario may stack several disturbances ([[disturbance]]):
 *                each has its own instance, state, random stream and outputs,
 *                and the host sums their forces and torques.
 *                In reset() it writes the privileged facts of the new episode:
 *                shot_impulse_body_n_s[3] and shot_duration_s[1] (0 if it
 *                delivers no shot; the host zeroes them before the call).
 *   TRIGGER      reads time_s, fire_time_s, expected_shot_time_s   writes trigger[1]
 *                Called once per policy step, after physics, at the new time_s.
 *                The value is the warning o_t the policy observes.
 *   CONTROLLER   reads command[4] (f_a N without gravity compensation,
 *                ω_ref x,y,z rad/s body), body_rate_rad_s, attitude_wxyz,
 *                rotor_speed_rad_s[N], state
 *                writes rotor_speed_cmd_rad_s[N] in [0, max_rotor_speed] (checked: see Outputs)
 *                Called once per physics sub-step. The rotors are the setup's
 *                rotor_position_m / rotor_spin (recoil/mixer.hpp allocates a
 *                wrench to them). Gets NULL for every shot time and fact.
 *   POLICY       reads observation[observation_size], state
 *                writes action[3] in [-1, 1] (checked: see Outputs): collective thrust, ω_ref x, ω_ref y
 *                Called once per policy step with the whole batch, on one thread,
 *                or on disjoint ranges concurrently if it sets RECOIL_FLAG_PARALLEL_POLICY.
 *                Only a policy that sets RECOIL_FLAG_PRIVILEGED (an oracle) gets
 *                shot_time_s, fire_time_s, expected_shot_time_s,
 *                shot_impulse_body_n_s (summed over the disturbances) and
 *                shot_duration_s; every other policy gets NULL for them.
 *
 * Rotors (recoil_setup.rotor_*): rotor i sits at rotor_position_m[3i..3i+2]
 * (body frame, m) and pushes its thrust f_i along body z; its yaw reaction
 * torque is rotor_spin[i] * c_q * f_i, rotor_spin = +1 or -1. The default
 * layout "quad_x" is rotor 1 at (+x,+y), 2 at (-x,+y), 3 at (-x,-y), 4 at
 * (+x,-y) times d/sqrt(2), spin +1 on 1 and 3, -1 on 2 and 4 (the ABI 1
 * airframe). The arrays are valid during create(): copy what you need.
 *
 * Observation (float, per environment): frames of RECOIL_OBS_FRAME_SIZE = 19
 * values, frame 0 the newest, then the H previous steps (observation_size =
 * 19 (H + 1)). A frame is [e_p (3, m, world), velocity (3, m/s, world),
 * R (9, body to world, row-major), body rate (3, rad/s), o_t (1)], with
 * e_p = position - set point. Action (float, 3): a[0] * max_collective_thrust_n
 * is the collective thrust f_a (N, without gravity compensation), a[1], a[2]
 * times max_body_rate_rad_s the body-rate references about x and y (rad/s).
 *
 * Call order in one policy step of length policy_dt_s, sub-step dt = policy_dt_s / substeps:
 *   policy.step (all envs)  ->  for each sub-step { disturbance.step; controller.step; physics }
 *   ->  trigger.step  ->  observation, reward, resets (reset() of every plugin for ended envs)
 *
 * Threading: disturbance, trigger and controller steps (and their resets) may
 * be called concurrently from several threads on DISJOINT ranges of
 * environments (first_env, count); so may two stacked disturbances' instances.
 * They must keep all mutable per-environment data in the host-owned `state`
 * and must not mutate the instance in step(). Policy steps are called from one
 * thread with every environment unless the policy sets RECOIL_FLAG_PARALLEL_POLICY.
 *
 * ABI 2 (this header) changed from ABI 1: N rotors (setup.rotor_count,
 * rotor_position_m, rotor_spin; batch.rotor_count; rotor arrays of N per row),
 * stacked disturbances, the privileged facts (batch.shot_impulse_body_n_s,
 * shot_duration_s, RECOIL_FLAG_PRIVILEGED), and shot times passed only to the
 * kinds listed above. docs/plugins.md, "Migrating from ABI 1 to ABI 2".
 *
 * Determinism: every plugin slot has its own random stream per environment
 * (`rng`); draw only with recoil_rng_uniform() so runs repeat bit for bit.
 *
 * Errors: a function that fails returns a non-zero status and writes a
 * one-line, NUL-terminated message into error->message. The host reports it
 * with the plugin's name and stops; it never continues on a failed call.
 *
 * Outputs are checked the same way for every kind, after each step(): an
 * output outside its range above stops the run like a failed call, with the
 * plugin, the environment, the time and the value ("controller plugin 'x':
 * returned the out-of-range rotor speed for env 3 at t = 0.5 s: rotor 2 =
 * 1e+09 rad/s (...)"; `recoil rollout` and `eval` exit 1). NaN and infinities
 * are outside every range. The ranges:
 *   DISTURBANCE  force and torque finite (of any size: a state that runs away
 *                is a diverged episode, exit 3, not a plugin error)
 *   TRIGGER      o_t finite, |o_t| <= 1e6 (it enters the observation as a float)
 *   CONTROLLER   every rotor speed in [0, max_rotor_speed_rad_s], to rounding:
 *                up to 1e-9 * max_rotor_speed_rad_s outside it is clamped, not refused
 *   POLICY       every action in [-1, 1], to rounding: up to 1e-6 outside it is
 *                clamped, not refused (a tanh in float may round to 1 + 2^-23)
 *
 * Crashes: a plugin runs in the host's process, so a fault in it (SIGSEGV,
 * SIGBUS, SIGILL, SIGFPE) ends the process. The host first writes one line
 * naming the plugin, its file and the call, e.g. "recoil: SIGSEGV in the
 * trigger plugin 'x' (/path/trigger_x.so), in its step()", removes its
 * temporary output files, and then lets the signal end the process.
 */
#ifndef RECOIL_PLUGIN_ABI_H
#define RECOIL_PLUGIN_ABI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bump on any change of the structs or the meaning of a field. */
#define RECOIL_ABI_VERSION 2u

#define RECOIL_OBS_FRAME_SIZE 19u
#define RECOIL_ACTION_SIZE 3u
/* The most rotors an airframe may have (and the fewest is 4). */
#define RECOIL_MAX_ROTORS 8u

typedef enum recoil_plugin_kind {
  RECOIL_KIND_DISTURBANCE = 1,
  RECOIL_KIND_TRIGGER = 2,
  RECOIL_KIND_CONTROLLER = 3,
  RECOIL_KIND_POLICY = 4
} recoil_plugin_kind;

typedef enum recoil_value_type {
  RECOIL_VALUE_NUMBER = 1,  /* TOML float or integer, as double */
  RECOIL_VALUE_INTEGER = 2, /* TOML integer */
  RECOIL_VALUE_BOOLEAN = 3, /* TOML boolean, passed as 0.0 / 1.0 */
  RECOIL_VALUE_STRING = 4   /* TOML string */
} recoil_value_type;

/* One key of a plugin's TOML sub-table. The host checks type and range and
 * rejects unknown keys before create() is called. */
typedef struct recoil_config_key {
  const char* name;          /* snake_case with a unit suffix, e.g. "duration_s" */
  recoil_value_type type;
  double default_number;     /* default for NUMBER, INTEGER, BOOLEAN */
  const char* default_text;  /* default for STRING (may be "") */
  double min_value;          /* inclusive bounds for NUMBER and INTEGER */
  double max_value;
  const char* doc;           /* one line, shown by `recoil plugins` */
} recoil_config_key;

/* Resolved configuration, one entry per declared key, in declaration order. */
typedef struct recoil_config {
  const double* numbers;      /* NUMBER, INTEGER, BOOLEAN values; NaN for strings */
  const char* const* texts;   /* STRING values; NULL for the other types */
  uint32_t count;             /* == config_key_count */
  const char* base_dir;       /* folder of the scenario file, for relative paths */
} recoil_config;

/* Fixed facts of the simulation, given to create(). */
typedef struct recoil_setup {
  uint32_t struct_size;                /* sizeof(recoil_setup) */
  uint32_t num_envs;                   /* environments in the whole batch */
  double mass_kg;
  double inertia_kg_m2[3];             /* principal, body frame */
  double arm_length_m;                 /* centre to rotor of a named layout; for an explicit
                                          rotor list, the largest |(x, y)| */
  double thrust_coefficient;           /* c_f, N / (rad/s)^2 */
  double yaw_torque_per_thrust_m;      /* c_q: rotor yaw torque = c_q * rotor thrust */
  double max_rotor_speed_rad_s;
  double gravity_m_s2;
  double policy_dt_s;                  /* one policy step */
  double physics_dt_s;                 /* one physics sub-step */
  double lead_time_s;                  /* T_t: warning lead before the expected shot */
  uint32_t observation_size;           /* floats per environment in `observation` */
  uint32_t action_size;                /* floats per environment in `action` (3) */
  double max_collective_thrust_n;      /* action[0] = ±1 maps to ±this (no gravity) */
  double max_body_rate_rad_s;          /* action[1..2] = ±1 maps to ±this */
  /* ABI 2 */
  uint32_t rotor_count;                /* number of rotors, 4..RECOIL_MAX_ROTORS */
  const double* rotor_position_m;      /* [rotor_count * 3] body frame, x fwd, z up */
  const double* rotor_spin;            /* [rotor_count] +1 or -1: yaw reaction torque = spin * c_q * rotor thrust */
} recoil_setup;

/* A view of `count` environments starting at global index first_env.
 * Pointers are already offset to the first row. Fields a kind does not use
 * may be NULL. No pointer may be kept after the call returns. */
typedef struct recoil_batch {
  uint32_t struct_size;                /* sizeof(recoil_batch) */
  uint32_t count;
  uint32_t first_env;
  uint32_t observation_size;           /* floats per row of observation */
  double dt_s;                         /* length of the interval this call covers */
  const double* time_s;                /* [1] episode time at the start of the interval; for a
                                          TRIGGER, the time after this step's physics, when the
                                          policy observes o_t */
  const double* fire_time_s;           /* [1] operator presses fire; +inf: no shot. TRIGGER,
                                          privileged POLICY; NULL otherwise */
  const double* expected_shot_time_s;  /* [1] fire + lead_time: what the warning announces. TRIGGER,
                                          privileged POLICY; NULL otherwise */
  const double* shot_time_s;           /* [1] when the shot really lands: expected - delta.
                                          DISTURBANCE, privileged POLICY; NULL otherwise */
  const double* position_m;            /* [3] world, relative to the set point */
  const double* velocity_m_s;          /* [3] world */
  const double* attitude_wxyz;         /* [4] unit quaternion, body to world */
  const double* body_rate_rad_s;       /* [3] body frame */
  const double* rotor_speed_rad_s;     /* [rotor_count] current rotor speeds */
  const double* command;               /* [4] controller input, see CONTROLLER */
  const float* observation;            /* [observation_size] policy input */
  double* state;                       /* [state_doubles_per_env] this plugin's, host-owned */
  uint64_t* rng;                       /* [1] this plugin's random stream */
  double* force_body_n;                /* [3] DISTURBANCE output */
  double* torque_body_nm;              /* [3] DISTURBANCE output */
  double* trigger;                     /* [1] TRIGGER output */
  double* rotor_speed_cmd_rad_s;       /* [rotor_count] CONTROLLER output */
  float* action;                       /* [3] POLICY output */
  /* ABI 2 */
  uint32_t rotor_count;                /* == setup.rotor_count: width of the rotor arrays */
  double* shot_impulse_body_n_s;       /* [3] DISTURBANCE writes it in reset(): the impulse its shots will
                                          deliver this episode (N s, body frame; 0 if none). For a POLICY
                                          with RECOIL_FLAG_PRIVILEGED: the sum over the disturbances. */
  double* shot_duration_s;             /* [1] same rules: the length of the (first) shot, s; 0 if none */
} recoil_batch;

typedef struct recoil_error {
  char message[512];
} recoil_error;

typedef struct recoil_plugin {
  uint32_t abi_version;                /* RECOIL_ABI_VERSION the plugin was built with */
  uint32_t struct_size;                /* sizeof(recoil_plugin) */
  recoil_plugin_kind kind;
  const char* name;                    /* unique per kind, e.g. "pulse" */
  const char* version;                 /* the plugin's own version, free text */
  const char* summary;                 /* one line */
  const recoil_config_key* config_keys;
  uint32_t config_key_count;
  uint32_t state_doubles_per_env;      /* host allocates this many doubles per env */
  uint32_t flags;                      /* RECOIL_FLAG_* bits */

  /* Check the configuration against the setup and build an instance. Return
   * NULL and fill *error on bad settings (name the key). */
  void* (*create)(const recoil_config* config, const recoil_setup* setup, recoil_error* error);
  void (*destroy)(void* instance);
  /* A new episode starts for the environments env_index[0..n) (indices into
   * the batch rows). Initialise their state; draw episode randomness here. */
  int (*reset)(void* instance, const recoil_batch* batch, const uint32_t* env_index, uint32_t n,
               recoil_error* error);
  int (*step)(void* instance, const recoil_batch* batch, recoil_error* error);
} recoil_plugin;

/* A POLICY whose step() may, like the other kinds, run concurrently on
 * disjoint ranges of environments (a per-environment controller). Without
 * it a policy gets one call with every environment, on one thread. */
#define RECOIL_FLAG_PARALLEL_POLICY 1u

/* "This policy reads privileged episode facts": the true shot time and the
 * drawn impulse (an oracle controller, for comparison). Only a policy with it
 * gets the shot times and facts in its batch; `recoil plugins` says so. */
#define RECOIL_FLAG_PRIVILEGED 2u

typedef uint32_t (*recoil_plugin_abi_version_fn)(void);
typedef const recoil_plugin* (*recoil_plugin_entry_fn)(void);

/* The random stream: splitmix64 (Steele, Lea, Flood 2014). Part of the ABI so
 * that host and plugins draw the same numbers on every compiler. */
static inline uint64_t recoil_rng_next(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/* Uniform in [0, 1), 53 bits. */
static inline double recoil_rng_uniform(uint64_t* state) {
  return (double)(recoil_rng_next(state) >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform in [lo, hi). */
static inline double recoil_rng_range(uint64_t* state, double lo, double hi) {
  return lo + (hi - lo) * recoil_rng_uniform(state);
}

#ifdef __cplusplus
}
#endif

#endif /* RECOIL_PLUGIN_ABI_H */
