#include "recoil/core/plugin_instance.hpp"

#include <cmath>
#include <limits>

#include "recoil/core/plugin_crash.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil {

recoil_config PluginConfig::view() const {
  return recoil_config{numbers.data(), text_pointers.data(), static_cast<uint32_t>(numbers.size()), base_dir.c_str()};
}

PluginConfig check_plugin_config(const recoil_plugin& plugin, const toml::table& config, const std::string& file,
                                 const std::string& slot, const std::string& base_dir, Diagnostics& diagnostics,
                                 const std::map<std::string, std::string>* origins) {
  PluginConfig out;
  out.base_dir = base_dir;
  TableReader reader(&config, slot + ".config", file, diagnostics, out.resolved);
  reader.use_origins(origins);
  for (uint32_t i = 0; i < plugin.config_key_count; ++i) {
    const recoil_config_key& key = plugin.config_keys[i];
    const Range range{key.min_value, key.max_value, false};
    double number = std::numeric_limits<double>::quiet_NaN();
    std::string text;
    switch (key.type) {
      case RECOIL_VALUE_NUMBER: number = reader.number(key.name, key.default_number, range); break;
      case RECOIL_VALUE_INTEGER:
        number = static_cast<double>(reader.integer(key.name, static_cast<int64_t>(key.default_number), range));
        break;
      case RECOIL_VALUE_BOOLEAN: number = reader.boolean(key.name, key.default_number != 0.0) ? 1.0 : 0.0; break;
      case RECOIL_VALUE_STRING: text = reader.text(key.name, key.default_text ? key.default_text : ""); break;
      default: diagnostics.error(std::string(plugin.name) + ": key '" + key.name + "' has an unknown value type");
    }
    out.numbers.push_back(number);
    out.texts.push_back(text);
  }
  reader.finish();
  for (uint32_t i = 0; i < plugin.config_key_count; ++i)
    out.text_pointers.push_back(plugin.config_keys[i].type == RECOIL_VALUE_STRING ? out.texts[i].c_str() : nullptr);
  return out;
}

PluginInstance::PluginInstance(std::shared_ptr<PluginLibrary> library, PluginConfig config, const recoil_setup& setup)
    : library_(std::move(library)), config_(std::move(config)) {
  // texts may have moved: point again into our own copy.
  for (size_t i = 0; i < config_.text_pointers.size(); ++i)
    if (config_.text_pointers[i]) config_.text_pointers[i] = config_.texts[i].c_str();
  const char* calls[] = {"create", "reset", "step", "destroy"};
  for (int c = 0; c < 4; ++c)
    crash_lines_[c] = " in the " + label() + " (" + library_path() + "), in its " + calls[c] + "()";
  recoil_error error{};
  const recoil_config view = config_.view();
  {
    const PluginCallMarker marker(crash_lines_[kCreate].c_str());
    instance_ = descriptor().create(&view, &setup, &error);
  }
  if (!instance_) throw PluginError(label() + ": " + (error.message[0] ? error.message : "create() failed"));
}

PluginInstance::~PluginInstance() {
  if (!instance_) return;
  const PluginCallMarker marker(crash_lines_[kDestroy].c_str());
  descriptor().destroy(instance_);
}

std::string PluginInstance::label() const {
  return std::string(kind_name(descriptor().kind)) + " plugin '" + descriptor().name + "'";
}

void PluginInstance::reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n) {
  if (n == 0) return;
  recoil_error error{};
  const PluginCallMarker marker(crash_lines_[kReset].c_str());
  if (descriptor().reset(instance_, &batch, env_index, n, &error) != 0)
    throw PluginError(label() + ": reset failed: " + (error.message[0] ? error.message : "no message"));
}

void PluginInstance::step(const recoil_batch& batch) {
  recoil_error error{};
  const PluginCallMarker marker(crash_lines_[kStep].c_str());
  if (descriptor().step(instance_, &batch, &error) != 0)
    throw PluginError(label() + ": step failed: " + (error.message[0] ? error.message : "no message"));
}

}  // namespace recoil
