// A curriculum inside one training: [[train.curriculum]] stages, each a set
// of scenario overrides that the training's episodes take on from an epoch.
//
//   [[train.curriculum]]
//   from_epoch = 100                                   # after epoch 100
//   set = ["reward.squared_error_weight_per_m2=3.0"]   # as --set writes them
//
// Stages are cumulative: the environments built after stage k's from_epoch
// fly the training scenario with the overrides of stages 1 … k, in order.
// The environments are rebuilt at each stage's from_epoch (as at a reseed,
// from the seed of that epoch), so a stage starts every episode afresh. A
// stage may change what the episodes draw and what the reward pays, not what
// the policy reads or commands: observation, trigger, action scaling, policy
// rate, episode length and environment count must stay the training's.
// No stages (the default): nothing here runs, the training is as before.
// No libtorch here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/scenario.hpp"

namespace recoil {
class Diagnostics;
class TableReader;
}  // namespace recoil

namespace recoil::learning {

struct CurriculumStage {
  uint32_t from_epoch = 0;        // the stage's environments are built after this epoch
  std::vector<std::string> set;   // "dotted.key=value" overrides on the training scenario
};

// Reads train.curriculum (absent: no stages) through the [train] reader:
// from_epoch strictly increasing and below `epochs`, every set entry of the
// form key=value. Records the stages in the reader's resolved table only when
// there are some, so a training without them resolves as before.
std::vector<CurriculumStage> read_curriculum(TableReader& train, uint32_t epochs, Diagnostics& diagnostics);

// How many stages are in force for environments built after `epoch` (0: the scenario's own).
size_t curriculum_stages_at(const std::vector<CurriculumStage>& stages, uint32_t epoch);

// True when a stage begins after `epoch`: the environments are rebuilt then.
bool curriculum_starts_after(const std::vector<CurriculumStage>& stages, uint32_t epoch);

// The scenario of every stage, index k for k stages in force (index 0 is
// `base` itself): base.document with the overrides of stages 1 … k. Throws
// ScenarioError naming the stage (file: train.curriculum[k]) when a stage's
// overrides are wrong or change what the policy reads or commands.
std::vector<Scenario> curriculum_scenarios(const Scenario& base, const std::vector<CurriculumStage>& stages);

}  // namespace recoil::learning
