// The C export: recoil_policy.h / recoil_policy.c (C99, no allocation, only
// <math.h>; weights as static const float arrays, the normaliser inside), and
// a recoil policy plugin around them with its CMakeLists.txt, so the very code
// a flight controller would run can be flown in the simulator.
#pragma once

#include <string>

#include "recoil/deploy/dense_policy.hpp"
#include "recoil/deploy/training_setup.hpp"

namespace recoil::deploy {

// With `training` (the scenario the policy was trained in), the header also
// carries the airframe, rate loop, warning, latency and trained ranges;
// without it, it says plainly that the policy file does not record them.
std::string c_header(const DensePolicy& policy, const TrainingSetup* training = nullptr);
std::string c_source(const DensePolicy& policy);
// policy plugin "<plugin_name>" (file policy_<plugin_name>.so) calling recoil_policy_act().
std::string plugin_source(const DensePolicy& policy, const std::string& plugin_name);
std::string plugin_cmake(const std::string& plugin_name);

// A float as a C literal that reads back as the same float ("0.25f", "-1e-05f").
std::string c_float_literal(float value);

}  // namespace recoil::deploy
