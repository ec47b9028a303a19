// The [shot] keys of a mission of several shots, and the [payload] table:
// read by the scenario reader (scenario.cpp) with the reader of their table.
#pragma once

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil {

// shots_min, shots_max, gap_min_s, gap_max_s of [shot], after its other keys
// (the checks use lead_time_s, jitter_s, lead_error_s and the episode length).
void read_mission_keys(TableReader& shot, Scenario& s, Diagnostics& diagnostics);

// [payload]: water_mass_kg, jet_speed_m_s, after [airframe] (the water is part of its mass).
void read_payload(TableReader& payload, Scenario& s, Diagnostics& diagnostics);

}  // namespace recoil
