/* The PX4 module's pure-C part (px4_module/recoil_px4_observation.c of an
 * export) on the host: PX4 states with a known answer worked out by hand in
 * recoil's frames (world z up with x along the set-point heading, body FLU),
 * the history, the action's mapping to vehicle_rates_setpoint, and one call of
 * the policy on an observation it built. Prints each failure. Built with
 * -DCHECK_WITHOUT_POLICY against a header of RECOIL_POLICY_HISTORY_STEPS > 0,
 * it checks the history's shift without a policy. */
#include <math.h>
#include <stdio.h>

#include "recoil_policy.h"
#include "recoil_px4_observation.h"

static int failures = 0;

static void expect(const char* what, float value, float expected) {
  if (!(fabsf(value - expected) <= 1e-6f)) {
    printf("%s: %.9g, expected %.9g\n", what, (double)value, (double)expected);
    ++failures;
  }
}

static void expect_rotation(const char* what, const float frame[RECOIL_POLICY_FRAME_SIZE], const float r[9]) {
  int k;
  for (k = 0; k < 9; ++k) expect(what, frame[RECOIL_POLICY_OBS_ROTATION + k], r[k]);
}

static recoil_px4_state level_state(void) {
  recoil_px4_state s = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}, 0};
  return s;
}

int main(void) {
  const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float frame[RECOIL_POLICY_FRAME_SIZE];
  recoil_px4_set_point north = {{0, 0, -3}, 0};
  recoil_px4_state s;
  int k;

  /* Level, facing north (the heading): NED (1, 2, -3) is 1 m ahead and 2 m to the
   * right of the set point (0, 0, -3): e_p = (1, -2, 0); v NED (0.5, -1, 2) is
   * forward, left and down: (0.5, 1, -2); FRD rates (p, q, r) -> FLU (p, -q, -r). */
  s = level_state();
  s.position_ned_m[0] = 1, s.position_ned_m[1] = 2, s.position_ned_m[2] = -3;
  s.velocity_ned_m_s[0] = 0.5f, s.velocity_ned_m_s[1] = -1, s.velocity_ned_m_s[2] = 2;
  s.body_rate_frd_rad_s[0] = 0.1f, s.body_rate_frd_rad_s[1] = 0.2f, s.body_rate_frd_rad_s[2] = 0.3f;
  s.trigger = 1;
  recoil_px4_observation_frame(&s, &north, frame);
  expect("level: e_p x", frame[RECOIL_POLICY_OBS_POSITION_ERROR + 0], 1);
  expect("level: e_p y", frame[RECOIL_POLICY_OBS_POSITION_ERROR + 1], -2);
  expect("level: e_p z", frame[RECOIL_POLICY_OBS_POSITION_ERROR + 2], 0);
  expect("level: v x", frame[RECOIL_POLICY_OBS_VELOCITY + 0], 0.5f);
  expect("level: v y", frame[RECOIL_POLICY_OBS_VELOCITY + 1], 1);
  expect("level: v z", frame[RECOIL_POLICY_OBS_VELOCITY + 2], -2);
  expect_rotation("level: R", frame, identity);
  expect("level: omega x", frame[RECOIL_POLICY_OBS_BODY_RATE + 0], 0.1f);
  expect("level: omega y", frame[RECOIL_POLICY_OBS_BODY_RATE + 1], -0.2f);
  expect("level: omega z", frame[RECOIL_POLICY_OBS_BODY_RATE + 2], -0.3f);
  expect("level: o_t", frame[RECOIL_POLICY_OBS_TRIGGER], 1);

  { /* Nose down by 0.3 rad (PX4 pitch -0.3): body x (cos, 0, -sin) in recoil's world,
     * body z up leans forward (sin, 0, cos): R02 = +sin 0.3, R20 = -sin 0.3. */
    const float c = cosf(0.3f), sn = sinf(0.3f);
    const float expected[9] = {c, 0, sn, 0, 1, 0, -sn, 0, c};
    s = level_state();
    s.attitude_q_wxyz[0] = cosf(-0.15f), s.attitude_q_wxyz[2] = sinf(-0.15f);
    recoil_px4_observation_frame(&s, &north, frame);
    expect_rotation("nose down: R", frame, expected);
  }
  { /* Right wing down by 0.2 rad (PX4 roll +0.2): body y (left) rises,
     * (0, cos, sin) in recoil's world: R21 = +sin 0.2, R12 = -sin 0.2. */
    const float c = cosf(0.2f), sn = sinf(0.2f);
    const float expected[9] = {1, 0, 0, 0, c, -sn, 0, sn, c};
    s = level_state();
    s.attitude_q_wxyz[0] = cosf(0.1f), s.attitude_q_wxyz[1] = sinf(0.1f);
    recoil_px4_observation_frame(&s, &north, frame);
    expect_rotation("right wing down: R", frame, expected);
  }
  { /* Heading east (pi/2) and facing it: R = identity; 1 m east is ahead (x),
     * 1 m north is to the left (y); a northward velocity is leftward. */
    const recoil_px4_set_point east = {{0, 0, 0}, 1.57079633f};
    s = level_state();
    s.attitude_q_wxyz[0] = cosf(0.785398163f), s.attitude_q_wxyz[3] = sinf(0.785398163f);
    s.position_ned_m[1] = 1;
    s.velocity_ned_m_s[0] = 2;
    recoil_px4_observation_frame(&s, &east, frame);
    expect_rotation("heading east: R", frame, identity);
    expect("heading east: e_p x", frame[RECOIL_POLICY_OBS_POSITION_ERROR + 0], 1);
    expect("heading east: e_p y", frame[RECOIL_POLICY_OBS_POSITION_ERROR + 1], 0);
    expect("heading east: v x", frame[RECOIL_POLICY_OBS_VELOCITY + 0], 0);
    expect("heading east: v y", frame[RECOIL_POLICY_OBS_VELOCITY + 1], 2);
  }
  { /* History: the first push fills every frame, the next goes first and shifts the rest. */
    float observation[RECOIL_POLICY_OBS_SIZE], first[RECOIL_POLICY_FRAME_SIZE], second[RECOIL_POLICY_FRAME_SIZE];
    unsigned seen = 0;
    for (k = 0; k < RECOIL_POLICY_FRAME_SIZE; ++k) first[k] = (float)k, second[k] = (float)(100 + k);
    recoil_px4_push_frame(observation, first, &seen);
    for (k = 0; k < RECOIL_POLICY_OBS_SIZE; ++k) expect("first push", observation[k], first[k % RECOIL_POLICY_FRAME_SIZE]);
    recoil_px4_push_frame(observation, second, &seen);
    for (k = 0; k < RECOIL_POLICY_FRAME_SIZE; ++k) expect("second push, frame 0", observation[k], second[k]);
    for (k = RECOIL_POLICY_FRAME_SIZE; k < RECOIL_POLICY_OBS_SIZE; ++k)
      expect("second push, older frames", observation[k], first[k % RECOIL_POLICY_FRAME_SIZE]);
    if (seen != 2) printf("frames seen: %u, expected 2\n", seen), ++failures;
  }
  { /* Action (0.5, 0.2, -0.4), 30 N and 3 rad/s limits, hover 30.411 N at 0.4
     * normalised: roll 0.6, pitch -(-1.2) = 1.2, thrust 45.411 N, thrust_body[2]
     * = -0.4 x 45.411 / 30.411; full thrust at 0.9 normalised hover saturates at -1. */
    const float action[3] = {0.5f, 0.2f, -0.4f}, full[3] = {1, 0, 0};
    recoil_px4_rates_setpoint sp;
    recoil_px4_rates_setpoint_from_action(action, 30.411f, 0.4f, 0.25f, &sp);
    expect("rates: roll", sp.roll_rad_s, 0.2f * (float)RECOIL_POLICY_MAX_BODY_RATE_RAD_S);
    expect("rates: pitch", sp.pitch_rad_s, 0.4f * (float)RECOIL_POLICY_MAX_BODY_RATE_RAD_S);
    expect("rates: yaw", sp.yaw_rad_s, -0.25f);
    expect("rates: thrust N", sp.collective_thrust_n, 30.411f + 0.5f * (float)RECOIL_POLICY_MAX_COLLECTIVE_THRUST_N);
    expect("rates: thrust_body z", sp.thrust_body_z, -0.4f * (30.411f + 15.0f) / 30.411f);
    recoil_px4_rates_setpoint_from_action(full, 30.411f, 0.9f, 0, &sp);
    expect("rates: saturated thrust_body z", sp.thrust_body_z, -1);
  }
#ifndef CHECK_WITHOUT_POLICY /* (the history check below builds against a header with more frames and no policy) */
  { /* The policy on an observation built here: three finite actions in [-1, 1]. */
    float observation[RECOIL_POLICY_OBS_SIZE], action[RECOIL_POLICY_ACTION_SIZE];
    unsigned seen = 0;
    s = level_state();
    s.position_ned_m[2] = -2.8f;
    recoil_px4_observation_frame(&s, &north, frame);
    recoil_px4_push_frame(observation, frame, &seen);
    recoil_policy_act(observation, action);
    for (k = 0; k < RECOIL_POLICY_ACTION_SIZE; ++k)
      if (!(action[k] >= -1.0f && action[k] <= 1.0f)) printf("action[%d] = %g\n", k, (double)action[k]), ++failures;
    /* Below the point it holds, at rest and level, the policy climbs: the z axis is the right way up. */
    if (!(action[0] > 0.0f)) printf("below the set point the collective thrust is %g, not > 0\n", (double)action[0]), ++failures;
    printf("policy, 0.2 m below the set point: action %.4f %.4f %.4f\n", (double)action[0], (double)action[1],
           (double)action[2]);
  }
#endif
  if (failures) {
    printf("%d checks failed\n", failures);
    return 1;
  }
  printf("recoil_px4_observation.c: frames, history and rate set points as worked out by hand\n");
  return 0;
}
