// Where a result came from: written as provenance.toml into every command's
// output folder, beside the resolved scenario(s). The recoil version and the
// git commit are those of the build; the plugins are the files that flew.
#pragma once

#include <string>
#include <vector>

namespace recoil {

class VecEnv;

struct PluginUse {
  std::string kind, name, version, file;
  int abi = 0;
};
// The plugins an environment flies with, slot by slot.
std::vector<PluginUse> plugins_in_use(VecEnv& env);

// The command line as typed (recorded once, at start-up).
void record_command_line(int argc, const char* const* argv);
const std::string& command_line();

std::string recoil_version();  // the project version of CMakeLists.txt, e.g. "0.2.0"
std::string recoil_commit();   // git commit of the source at build time, "+ local changes" if dirty; "unknown"

// Writes DIR/provenance.toml: version, commit, command line, working folder,
// start time (UTC) and, per group (a policy's name for eval; "" for one set),
// the plugin files with their versions.
struct PluginGroup {
  std::string label;
  std::vector<PluginUse> plugins;
};
void write_provenance(const std::string& out_dir, const std::vector<PluginGroup>& groups);

}  // namespace recoil
