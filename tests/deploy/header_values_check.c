/* The constants of recoil_policy.h exported from it_policy.pt with
 * --scenario scenarios/train_it_policy.toml, against values written down by
 * hand from that scenario file (and, where it sets nothing, from the
 * defaults documented in core/include/recoil/core/scenario.hpp, airframe.hpp,
 * plugins/controller/rate_pid/rate_pid.cpp and plugins/common/shaped_trigger.hpp).
 * Compiled as strict C99 against the exported header: the constants are
 * usable C as a flight controller would use them. Prints each failure. */
#include <math.h>
#include <stdio.h>

#include "recoil_policy.h"

static int failures = 0;

static void expect(const char* name, double value, double expected) {
  if (!(fabs(value - expected) <= 1e-12 * (fabs(expected) > 1.0 ? fabs(expected) : 1.0))) {
    printf("%s = %.17g, expected %.17g\n", name, value, expected);
    ++failures;
  }
}

#define EXPECT(name, expected) expect(#name, (double)(name), (expected))

int main(void) {
  static const double positions[RECOIL_ROTOR_COUNT][3] = RECOIL_ROTOR_POSITIONS_M;
  static const double spins[RECOIL_ROTOR_COUNT] = RECOIL_ROTOR_SPINS;
  /* quad_x, arm d = 0.28 m: rotors at (+-d cos 45deg, +-d sin 45deg, 0), front-left first, counter-clockwise. */
  const double a = 0.28 * sqrt(0.5);
  const double expected_positions[4][3] = {{a, a, 0}, {-a, a, 0}, {-a, -a, 0}, {a, -a, 0}};
  const double expected_spins[4] = {1, -1, 1, -1};
  int i, k;

  EXPECT(RECOIL_TRAINING_SCENARIO_RECORDED, 1);
  /* What the policy file records. */
  EXPECT(RECOIL_POLICY_OBS_SIZE, 19);
  EXPECT(RECOIL_POLICY_FRAME_SIZE, 19);
  EXPECT(RECOIL_POLICY_OBS_POSITION_ERROR, 0);
  EXPECT(RECOIL_POLICY_OBS_VELOCITY, 3);
  EXPECT(RECOIL_POLICY_OBS_ROTATION, 6);
  EXPECT(RECOIL_POLICY_OBS_BODY_RATE, 15);
  EXPECT(RECOIL_POLICY_OBS_TRIGGER, 18);
  EXPECT(RECOIL_POLICY_DT_S, 0.01);
  EXPECT(RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N, 30.0);
  EXPECT(RECOIL_POLICY_MAX_BODY_RATE_RAD_S, 3.0);
  EXPECT(RECOIL_POLICY_NORMALIZES_OBSERVATION, 1);
  EXPECT(RECOIL_POLICY_OBSERVATION_CLIP, 5.0); /* train.observation_clip's default */

  /* [airframe]: mass 3.1 kg, g 9.81 (default), so hover thrust m g = 30.411 N. */
  EXPECT(RECOIL_AIRFRAME_MASS_KG, 3.1);
  EXPECT(RECOIL_AIRFRAME_GRAVITY_M_S2, 9.81);
  EXPECT(RECOIL_AIRFRAME_HOVER_THRUST_N, 30.411);
  EXPECT(RECOIL_AIRFRAME_INERTIA_X_KG_M2, 0.039);
  EXPECT(RECOIL_AIRFRAME_INERTIA_Y_KG_M2, 0.039);
  EXPECT(RECOIL_AIRFRAME_INERTIA_Z_KG_M2, 0.061);
  EXPECT(RECOIL_ROTOR_COUNT, 4);
  for (i = 0; i < 4; ++i) {
    for (k = 0; k < 3; ++k) expect("RECOIL_ROTOR_POSITIONS_M[i][k]", positions[i][k], expected_positions[i][k]);
    expect("RECOIL_ROTOR_SPINS[i]", spins[i], expected_spins[i]);
  }
  EXPECT(RECOIL_ROTOR_THRUST_COEFFICIENT, 2.5e-5);
  EXPECT(RECOIL_ROTOR_YAW_TORQUE_PER_THRUST_M, 0.02);
  EXPECT(RECOIL_ROTOR_MAX_SPEED_RAD_S, 800.0);
  EXPECT(RECOIL_ROTOR_MAX_THRUST_N, 16.0); /* 2.5e-5 x 800^2 */
  EXPECT(RECOIL_ROTOR_TIME_CONSTANT_S, 0.0);
  /* Four rotors at full speed lift 64 N: 2.1 times the hover thrust. */
  expect("4 max thrust / hover", RECOIL_ROTOR_COUNT * RECOIL_ROTOR_MAX_THRUST_N / RECOIL_AIRFRAME_HOVER_THRUST_N,
         64.0 / 30.411);

  /* [controller] rate_pid with its defaults, at policy_dt_s / physics_substeps = 0.01 / 1. */
  EXPECT(RECOIL_RATE_LOOP_DT_S, 0.01);
  EXPECT(RECOIL_RATE_LOOP_KP_XY_PER_S, 25.0);
  EXPECT(RECOIL_RATE_LOOP_KP_Z_PER_S, 15.0);
  EXPECT(RECOIL_RATE_LOOP_KI_XY_PER_S2, 20.0);
  EXPECT(RECOIL_RATE_LOOP_KI_Z_PER_S2, 10.0);
  EXPECT(RECOIL_RATE_LOOP_KD_XY, 0.02);
  EXPECT(RECOIL_RATE_LOOP_KD_Z, 0.0);
  EXPECT(RECOIL_RATE_LOOP_INTEGRAL_LIMIT_RAD, 0.5);

  /* [trigger] pulse (level 1 by default), [shot] lead 0.5 s, jitter 0.05 s, no faults. */
  EXPECT(RECOIL_TRIGGER_LEVEL, 1.0);
  EXPECT(RECOIL_LEAD_TIME_S, 0.5);
  EXPECT(RECOIL_LEAD_JITTER_S, 0.05);
  EXPECT(RECOIL_LEAD_ERROR_MIN_S, 0.0);
  EXPECT(RECOIL_LEAD_ERROR_MAX_S, 0.0);
  EXPECT(RECOIL_FALSE_ALARM_PROBABILITY, 0.0);
  EXPECT(RECOIL_UNANNOUNCED_PROBABILITY, 0.0);

  /* [action] defaults: no yaw rate, no latency. */
  EXPECT(RECOIL_ACTION_YAW_RATE_RAD_S, 0.0);
  EXPECT(RECOIL_ACTION_LATENCY_MIN_STEPS, 0);
  EXPECT(RECOIL_ACTION_LATENCY_MAX_STEPS, 0);

  /* [initial]: +-0.5 m, +-2.5 m/s, +-0.6 rad, +-2 rad/s on every axis. */
  EXPECT(RECOIL_TRAINED_INITIAL_POSITION_X_M, 0.5);
  EXPECT(RECOIL_TRAINED_INITIAL_POSITION_Y_M, 0.5);
  EXPECT(RECOIL_TRAINED_INITIAL_POSITION_Z_M, 0.5);
  EXPECT(RECOIL_TRAINED_INITIAL_VELOCITY_X_M_S, 2.5);
  EXPECT(RECOIL_TRAINED_INITIAL_VELOCITY_Y_M_S, 2.5);
  EXPECT(RECOIL_TRAINED_INITIAL_VELOCITY_Z_M_S, 2.5);
  EXPECT(RECOIL_TRAINED_INITIAL_ROLL_RAD, 0.6);
  EXPECT(RECOIL_TRAINED_INITIAL_PITCH_RAD, 0.6);
  EXPECT(RECOIL_TRAINED_INITIAL_YAW_RAD, 0.6);
  EXPECT(RECOIL_TRAINED_INITIAL_BODY_RATE_X_RAD_S, 2.0);
  EXPECT(RECOIL_TRAINED_INITIAL_BODY_RATE_Y_RAD_S, 2.0);
  EXPECT(RECOIL_TRAINED_INITIAL_BODY_RATE_Z_RAD_S, 2.0);
  /* [observation]: no noise. */
  EXPECT(RECOIL_TRAINED_POSITION_NOISE_M, 0.0);
  EXPECT(RECOIL_TRAINED_VELOCITY_NOISE_M_S, 0.0);
  EXPECT(RECOIL_TRAINED_ATTITUDE_NOISE, 0.0);
  EXPECT(RECOIL_TRAINED_BODY_RATE_NOISE_RAD_S, 0.0);

  if (failures) {
    printf("%d constants differ from the training scenario\n", failures);
    return 1;
  }
  printf("recoil_policy.h: every constant equals the training scenario's value\n");
  return 0;
}
