// What a policy file records of its training, for the pipeline (policy_world.hpp).
// A header without libtorch, for the commands that only need this record.
#pragma once

#include <string>

#include "recoil/pipeline/policy_world.hpp"

namespace recoil::learning {

// The record of the policy in `policy_file`: its action scaling, history,
// trigger and training world. Throws PolicyFileError for a bad file.
pipeline::PolicyRecord read_policy_record(const std::string& policy_file);

// How many times read_policy_record has read a file in this process (tests:
// an evaluation reads each policy file's record once).
long policy_record_reads();

}  // namespace recoil::learning
