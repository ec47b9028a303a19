// Hover trim (train.trim_hover). A policy has no integral action: it settles
// where its mean action is the hover action, and for a trained actor that
// point lies centimetres off the set point (docs/results/robustness.md:
// 2–3 cm in x for most fine-tunings of it_robust). Over a 10 s episode such
// an offset alone is most of the RMSE p_x the evaluation reports. Trimming
// shifts the actor's output bias by its mean action at the exact hover state,
// so that the set point itself is where it commands hover, as a pilot trims
// an airframe; every other action moves by the same few hundredths.
#pragma once

#include <array>

#include "recoil/learning/policy_file.hpp"
#include "recoil/plugin_abi.h"

namespace recoil::learning {

// Hovering at the set point: e_p = 0, ṗ = 0, R = I (row-major), ω = 0, o_t = 0.
std::array<float, RECOIL_OBS_FRAME_SIZE> hover_frame();

// The actor's mean action (normalised, before the ±1 clamp) on the hover
// frame, every history frame the same, through the policy's own normalisation.
std::array<double, RECOIL_ACTION_SIZE> hover_action(const PolicyFile& policy);

// A deep copy of `policy` whose actor's output bias is shifted by
// −hover_action(policy): its mean action at hover is then 0 (to float
// rounding). `policy` is unchanged.
PolicyFile trimmed_at_hover(const PolicyFile& policy);

}  // namespace recoil::learning
