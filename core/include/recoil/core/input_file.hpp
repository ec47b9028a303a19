// Reading a small input file (a scenario, a sweep file) defensively: it must
// be a regular file or a pipe, non-empty, and at most max_bytes long, so a
// folder, /dev/null or /dev/zero is a clear error rather than a run of the
// defaults or a read that never ends.
#pragma once

#include <cstddef>
#include <string>

namespace recoil {

// Scenario and sweep files are a few kB; 1 MiB is far beyond any real one.
inline constexpr size_t kMaxScenarioFileBytes = 1 << 20;

// The file's bytes. Throws std::runtime_error "PATH: why" (`what` names the
// kind of file in messages: "scenario file").
std::string read_input_file(const std::string& path, const std::string& what, size_t max_bytes = kMaxScenarioFileBytes);

}  // namespace recoil
