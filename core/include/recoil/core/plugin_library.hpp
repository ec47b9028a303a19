// Finding and opening plugin libraries (Boost.DLL), and the ABI handshake.
//
// A plugin of kind K named N lives in a file K_N.so on the search path: the
// build's lib/recoil/plugins folder (found beside the running binary), the
// folders in RECOIL_PLUGIN_PATH (colon-separated), and a scenario's
// [plugins] search_path. A scenario may also name a .so file directly.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/plugin_abi.h"

namespace recoil {

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* kind_name(recoil_plugin_kind kind);

// One opened plugin library. The descriptor stays valid while this lives.
class PluginLibrary {
 public:
  // Opens `path`, checks recoil_plugin_abi_version() before anything else,
  // then struct_size and kind. Throws PluginError naming the file.
  static std::shared_ptr<PluginLibrary> open(const std::string& path);
  ~PluginLibrary();

  const recoil_plugin& descriptor() const { return *descriptor_; }
  const std::string& path() const { return path_; }

 private:
  struct Handle;
  PluginLibrary(std::unique_ptr<Handle> handle, const recoil_plugin* descriptor, std::string path);
  std::unique_ptr<Handle> handle_;
  const recoil_plugin* descriptor_;
  std::string path_;
};

struct PluginListing {
  std::string path;
  std::shared_ptr<PluginLibrary> library;  // null if it could not be opened
  std::string problem;                     // why not
};

class PluginRegistry {
 public:
  // `extra_dirs` come first (a scenario's own folders), then RECOIL_PLUGIN_PATH, then the build's folder.
  explicit PluginRegistry(std::vector<std::string> extra_dirs = {});

  // By name ("pulse") or by path ("x/trigger_pulse.so"); checks the kind.
  std::shared_ptr<PluginLibrary> find(recoil_plugin_kind kind, const std::string& name_or_path);
  // Every .so in the search path, opened or with the reason it was not.
  std::vector<PluginListing> scan();
  const std::vector<std::string>& search_path() const { return dirs_; }

 private:
  std::shared_ptr<PluginLibrary> open_cached(const std::string& path);
  std::vector<std::string> dirs_;
  std::vector<std::pair<std::string, std::shared_ptr<PluginLibrary>>> cache_;
};

// The folder of plugins that came with this binary (<exe>/../lib/recoil/plugins).
std::string builtin_plugin_dir();

}  // namespace recoil
