// What train.privileged_critic adds to the critic's input: facts of the
// episode the actor never observes (asymmetric actor-critic). With them the
// value baseline knows whether and when the shot really comes, how large it
// is and what the real airframe is, so the advantage of a pre-move is not
// drowned in the lottery between a false alarm, a nominal and a long shot.
// The actor's gradient stays unbiased: a baseline may depend on anything but
// the action. Only the critic reads them, so policy files do not change.
#pragma once

#include <cstdint>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil::learning {

// Each fact scaled to about [-1, 1] (clipped where it can be large):
//   0  time until the first shot, s, clipped to [0, 1] (1 without a shot to come)
//   1  time since the first shot, s, clipped to [0, 1] (0 before it, or without one)
//   2  1 if the episode has a shot, else 0
//   3  1 if the episode was warned (the trigger fires), else 0
//   4  the shots' summed impulse |J|, N s, / 10 (0 without a shot)
//   5  the longest first shot's duration, s, / 0.01 (0 without a shot)
//   6  (real mass / nominal − 1) · 10
//   7  (real inertia J_xx / nominal − 1) · 10
//   8  (real thrust coefficient / nominal − 1) · 10
//   9  action latency, policy steps
//   10 the rotor lag's exp(−dt/τ) per physics step (0: none)
//   11–13 the disturbances' summed force, body frame, mean over the last
//      policy step, N, / 100, clipped to [−10, 10]
inline constexpr uint32_t kPrivilegedFactCount = 14;

// Writes env's kPrivilegedFactCount facts to out, from the buffers as they
// stand (after a step: the observation's time).
void write_privileged_facts(const EnvBuffers& buffers, const AirframeParams& nominal, uint32_t env, float* out);

}  // namespace recoil::learning
