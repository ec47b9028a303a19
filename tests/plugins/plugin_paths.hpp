// Where the tests find the built plugin libraries (RECOIL_PLUGIN_DIR comes
// from tests/plugins/CMakeLists.txt).
#pragma once

#include <string>

#ifndef RECOIL_PLUGIN_DIR
#error "RECOIL_PLUGIN_DIR must name the folder of the built plugin libraries"
#endif

namespace recoil::test {

// plugin_library("trigger", "pulse") -> ".../trigger_pulse.so"
inline std::string plugin_library(const std::string& kind, const std::string& name) {
  return std::string(RECOIL_PLUGIN_DIR) + "/" + kind + "_" + name + ".so";
}

}  // namespace recoil::test
