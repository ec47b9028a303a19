// A scenario's world and the protocol's changes to it, merged into the
// scenario's document before the reader reads it (world.cpp; the order is
// read_document's in scenario.cpp).
#pragma once

#include <optional>
#include <string>

#include <toml++/toml.h>

#include "recoil/core/airframe_params.hpp"
#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"

namespace recoil {

// The world file the document names ("" without one).
std::string world_file_of(const toml::table& document);

// A --world or --set patch that replaces the document's world.
void apply_world_patch(toml::table& document, const ScenarioPatch& patch);

// The document's own `world = "..."` file merged under it.
void merge_own_world(toml::table& document, const std::string& file);

// `world_set = ["key=value", ...]`: world keys applied after the world.
void apply_world_set(toml::table& document, const std::string& file, Diagnostics& diagnostics);

// Whether the protocol changes its world's cannon ([cannon] or [[added_disturbance]]).
bool has_protocol_cannon(const toml::table& document);

// [[added_disturbance]] entries appended to the world's disturbances.
void apply_added_disturbances(toml::table& document, const std::string& file, Diagnostics& diagnostics);

// [cannon] max_recovery_s, kept by apply_cannon_scales for after [airframe] is read.
struct CannonRecoveryCap {
  double max_recovery_s;
  std::string where;  // "file:line:column: cannon.max_recovery_s"
};

// [cannon]'s scales and [cannon.config] applied to the first disturbance's
// config; returns max_recovery_s when the protocol sets it.
std::optional<CannonRecoveryCap> apply_cannon_scales(toml::table& document, const std::string& file,
                                                     Diagnostics& diagnostics);

// The cap on the cannon's ranges, from the airframe as the reader read it
// (its thrust reserve: every rotor at full speed less the weight).
void apply_cannon_recovery_cap(toml::table& document, const AirframeParams& airframe, const CannonRecoveryCap& cap,
                               Diagnostics& diagnostics);

}  // namespace recoil
