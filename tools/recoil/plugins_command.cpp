// `recoil plugins`: every plugin on the search path, with its configuration keys.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/plugin_library.hpp"

namespace recoil::cli {

namespace {

std::string value_text(const recoil_config_key& key) {
  char buffer[64];
  switch (key.type) {
    case RECOIL_VALUE_STRING: return std::string("\"") + (key.default_text ? key.default_text : "") + "\"";
    case RECOIL_VALUE_BOOLEAN: return key.default_number != 0 ? "true" : "false";
    case RECOIL_VALUE_INTEGER: std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(key.default_number)); return buffer;
    default:
      return number_text(key.default_number, NumberFormat::significant(6));
  }
}

std::string range_text(const recoil_config_key& key) {
  if (key.type != RECOIL_VALUE_NUMBER && key.type != RECOIL_VALUE_INTEGER) return "";
  return " in [" + number_text(key.min_value, NumberFormat::significant(6)) + ", " +
         number_text(key.max_value, NumberFormat::significant(6)) + "]";
}

int list_plugins(const std::vector<std::string>& extra_dirs) {
  PluginRegistry registry(extra_dirs);
  const auto listings = registry.scan();
  std::printf("search path:");
  for (const auto& dir : registry.search_path()) std::printf(" %s", dir.c_str());
  std::printf("\n");
  int found = 0;
  for (const auto& listing : listings) {
    if (!listing.library) continue;
    const recoil_plugin& d = listing.library->descriptor();
    ++found;
    std::printf("\n%-12s %-16s ABI %u  version %s\n  %s\n  file: %s\n", kind_name(d.kind), d.name, d.abi_version,
                d.version ? d.version : "?", d.summary ? d.summary : "", listing.path.c_str());
    if (d.kind == RECOIL_KIND_POLICY && (d.flags & RECOIL_FLAG_PRIVILEGED))
      std::printf("  privileged: reads the true shot time and force\n");
    for (uint32_t i = 0; i < d.config_key_count; ++i) {
      const recoil_config_key& key = d.config_keys[i];
      std::printf("    %-22s = %-12s%s  %s\n", key.name, value_text(key).c_str(), range_text(key).c_str(),
                  key.doc ? key.doc : "");
    }
  }
  for (const auto& listing : listings)
    if (!listing.library) std::printf("\nskipped %s\n", listing.problem.c_str());
  std::printf("\n%d plugins\n", found);
  return found > 0 ? 0 : 1;
}

}  // namespace

Command register_plugins(CLI::App& app) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("plugins", "List every plugin on the search path");
  cmd->add_option("--plugin-path", *dirs, "Extra folders to search first");
  return {cmd, [dirs] { return list_plugins(*dirs); }};
}

}  // namespace recoil::cli
