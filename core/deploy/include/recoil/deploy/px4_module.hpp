// The PX4-module skeleton of an export (px4_module/): a work-queue module in
// the pattern of PX4's mc_nn_control that builds the policy's observation
// from uORB topics, calls recoil_policy_act() at the policy rate and
// publishes body rates and thrust for PX4's rate loop. It is written, not
// compiled, here: recoil has no PX4 tree to build it in. Its pure-C part
// (recoil_px4_observation.h/.c: the frames, the history, the action's
// mapping) is compiled and tested on the host (tests/deploy).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "recoil/deploy/dense_policy.hpp"
#include "recoil/deploy/training_setup.hpp"

namespace recoil::deploy {

inline constexpr const char* kPx4ModuleFolder = "px4_module";

// The module's files, names relative to px4_module/ (recoil_policy.h/.c are
// added beside them by export_policy). `training` may be null.
std::vector<std::pair<std::string, std::string>> px4_module_files(const DensePolicy& policy,
                                                                  const TrainingSetup* training);

// recoil_px4_observation.h / .c (px4_observation.cpp).
std::string px4_observation_header();
std::string px4_observation_source();

}  // namespace recoil::deploy
