// libFuzzer target: the scenario reader with --set overrides. The input is
// the TOML text, then, after each NUL byte, one --set assignment. Anything
// but a ScenarioError (a crash, a sanitizer report, another exception) is a
// finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t nul = input.find('\0', start);
    parts.push_back(input.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
    if (nul == std::string::npos) break;
    start = nul + 1;
  }
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  try {
    const recoil::Scenario scenario = recoil::parse_scenario(parts[0], "fuzz.toml", overrides);
    // What the commands do next with a scenario that was accepted.
    (void)scenario.observation_size();
    (void)scenario.timing.physics_dt_s();
  } catch (const recoil::ScenarioError&) {
  }
  return 0;
}
