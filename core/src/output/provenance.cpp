#include "recoil/core/provenance.hpp"

#include <ctime>
#include <filesystem>

#include <toml++/toml.h>

#include "recoil/core/output_file.hpp"
#include "recoil/core/plugin_instance.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil_build_info.hpp"  // generated at build time: RECOIL_BUILD_VERSION, RECOIL_BUILD_COMMIT

namespace recoil {

namespace {
std::string& recorded_command_line() {
  static std::string line;
  return line;
}
}  // namespace

std::vector<PluginUse> plugins_in_use(VecEnv& env) {
  std::vector<PluginUse> uses;
  std::vector<std::pair<recoil_plugin_kind, PluginInstance*>> plugins;
  for (PluginInstance* disturbance : env.disturbance_plugins()) plugins.emplace_back(RECOIL_KIND_DISTURBANCE, disturbance);
  for (auto kind : {RECOIL_KIND_TRIGGER, RECOIL_KIND_CONTROLLER, RECOIL_KIND_POLICY}) plugins.emplace_back(kind, env.plugin(kind));
  for (const auto& [kind, plugin] : plugins) {
    if (!plugin) continue;
    const recoil_plugin& d = plugin->descriptor();
    uses.push_back({kind_name(kind), d.name, d.version ? d.version : "", plugin->library_path(),
                    static_cast<int>(d.abi_version)});
  }
  return uses;
}

void record_command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_of(" \t\"'$\\;&|<>()*?[]{}") == std::string::npos;
    if (!plain) {  // quoted for a POSIX shell, so the line can be pasted back
      std::string quoted = "'";
      for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      arg = quoted + "'";
    }
    line += (i ? " " : "") + arg;
  }
  recorded_command_line() = line;
}

const std::string& command_line() { return recorded_command_line(); }

std::string recoil_version() { return RECOIL_BUILD_VERSION; }
std::string recoil_commit() { return RECOIL_BUILD_COMMIT; }

void write_provenance(const std::string& out_dir, const std::vector<PluginGroup>& groups) {
  toml::table recoil_table{{"version", recoil_version()}, {"commit", recoil_commit()}};
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::error_code ec;
  toml::table run{{"command", command_line()},
                  {"working_directory", std::filesystem::current_path(ec).string()},
                  {"written_utc", std::string(stamp)}};
  toml::array plugins;
  for (const PluginGroup& group : groups)
    for (const PluginUse& use : group.plugins) {
      toml::table entry{{"kind", use.kind}, {"name", use.name}, {"version", use.version}, {"abi", use.abi},
                        {"file", use.file}};
      if (!group.label.empty()) entry.insert("for", group.label);
      plugins.push_back(std::move(entry));
    }
  toml::table document{{"recoil", std::move(recoil_table)}, {"run", std::move(run)}, {"plugin", std::move(plugins)}};
  OutputFile file(out_dir + "/provenance.toml");
  file.stream() << "# Where these results came from: the build, the command, the plugin files.\n"
                << toml::toml_formatter(document) << "\n";
  file.commit();
}

}  // namespace recoil
