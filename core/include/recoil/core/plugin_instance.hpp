// A created plugin: its library, its checked configuration, its instance.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/plugin_library.hpp"

namespace recoil {

// A plugin's configuration checked against its declared keys (unknown keys,
// types, ranges), with defaults filled in.
struct PluginConfig {
  std::vector<double> numbers;
  std::vector<std::string> texts;
  std::vector<const char*> text_pointers;  // into texts; null for non-strings
  std::string base_dir;
  toml::table resolved;  // for the resolved scenario
  recoil_config view() const;
};

// Errors go to `diagnostics` as "file:line: slot.config.key: message";
// `origins` (PluginChoice::config_origins) say where each key came from.
PluginConfig check_plugin_config(const recoil_plugin& plugin, const toml::table& config, const std::string& file,
                                 const std::string& slot, const std::string& base_dir, Diagnostics& diagnostics,
                                 const std::map<std::string, std::string>* origins = nullptr);

class PluginInstance {
 public:
  PluginInstance(std::shared_ptr<PluginLibrary> library, PluginConfig config, const recoil_setup& setup);
  ~PluginInstance();
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n);
  void step(const recoil_batch& batch);

  const recoil_plugin& descriptor() const { return library_->descriptor(); }
  const std::string& library_path() const { return library_->path(); }
  const PluginConfig& config() const { return config_; }
  std::string label() const;  // "trigger 'pulse'"

 private:
  std::shared_ptr<PluginLibrary> library_;
  PluginConfig config_;
  void* instance_ = nullptr;
  // What the crash handler prints while each call runs (plugin_crash.hpp).
  enum Call { kCreate, kReset, kStep, kDestroy };
  std::string crash_lines_[4];
};

}  // namespace recoil
