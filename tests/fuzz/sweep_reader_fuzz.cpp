// libFuzzer target: the sweep file reader and the job grid it expands to.
// The input is the sweep's TOML text, then, after a NUL byte, a --shard text.
// Anything but a ScenarioError from the reader or std::invalid_argument from
// --shard (a crash, a sanitizer report, another exception, a job grid that
// breaks its promises) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/core/diagnostics.hpp"
#include "recoil/pipeline/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t nul = input.find('\0');
  const std::string text = input.substr(0, nul);
  recoil::pipeline::SweepConfig sweep;
  try {
    sweep = recoil::pipeline::parse_sweep(text, "/fuzz/sweep.toml");
  } catch (const recoil::ScenarioError&) {
    return 0;
  }
  size_t expected = 1;
  for (const auto& axis : sweep.axes) expected *= axis.values.size();
  const std::vector<recoil::pipeline::SweepJob> jobs = recoil::pipeline::expand_sweep(sweep);
  if (jobs.size() != expected) std::abort();
  for (size_t i = 0; i < jobs.size(); ++i)
    if (jobs[i].index != i || jobs[i].labels.size() != sweep.axes.size()) std::abort();
  if (nul != std::string::npos) {
    try {
      const auto [index, count] = recoil::pipeline::parse_shard(input.substr(nul + 1));
      if (!(index < count)) std::abort();
      size_t in_shards = 0;
      for (uint32_t k = 0; k < count && k < 4; ++k) in_shards += recoil::pipeline::shard(jobs, k, count).size();
      if (count <= 4 && in_shards != jobs.size()) std::abort();  // every job in exactly one share
    } catch (const std::invalid_argument&) {
    }
  }
  return 0;
}
