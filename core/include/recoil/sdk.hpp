// recoil plugin SDK for C++ authors: write a class, declare it with
// RECOIL_PLUGIN, build it with recoil_add_plugin() from the CMake package.
//
//   struct MyTrigger {
//     MyTrigger(const recoil::sdk::Config& config, const recoil_setup& setup);
//     void reset(const recoil_batch& batch, const uint32_t* env_index, uint32_t n);
//     void step(const recoil_batch& batch) const;   // const: see threading in plugin_abi.h
//   };
//   static const recoil_config_key kKeys[] = {
//     {"level", RECOIL_VALUE_NUMBER, 1.0, "", 0.0, 10.0, "signal level while on"}};
//   RECOIL_PLUGIN(MyTrigger, RECOIL_KIND_TRIGGER, "my_trigger", "1.0", "what it does", kKeys, 0)
//
// Exceptions thrown by the class become error returns with their message, so
// a plugin never takes the host down with it.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>

#include "recoil/plugin_abi.h"

namespace recoil::sdk {

// Read access to the host-checked configuration by key name.
class Config {
 public:
  Config(const recoil_config& config, const recoil_config_key* keys, uint32_t key_count)
      : config_(config), keys_(keys), key_count_(key_count) {}

  double number(const char* name) const { return config_.numbers[index(name)]; }
  int64_t integer(const char* name) const { return static_cast<int64_t>(number(name)); }
  bool flag(const char* name) const { return number(name) != 0.0; }
  std::string text(const char* name) const {
    const char* value = config_.texts[index(name)];
    return value ? value : "";
  }
  std::string base_dir() const { return config_.base_dir ? config_.base_dir : ""; }

 private:
  uint32_t index(const char* name) const {
    for (uint32_t i = 0; i < key_count_; ++i)
      if (std::strcmp(keys_[i].name, name) == 0) return i;
    throw std::logic_error(std::string("plugin asked for undeclared config key '") + name + "'");
  }
  const recoil_config& config_;
  const recoil_config_key* keys_;
  uint32_t key_count_;
};

inline void write_error(recoil_error* error, const char* message) {
  if (!error) return;
  std::strncpy(error->message, message, sizeof(error->message) - 1);
  error->message[sizeof(error->message) - 1] = '\0';
}

// A class opts into descriptor flags with `static constexpr uint32_t kFlags = ...;`.
template <class Impl>
constexpr uint32_t flags_of() {
  if constexpr (requires { Impl::kFlags; })
    return Impl::kFlags;
  else
    return 0u;
}

// A parallel policy's step() is called through a const pointer too.
template <class Impl, recoil_plugin_kind Kind>
constexpr bool steps_concurrently() {
  return Kind != RECOIL_KIND_POLICY || (flags_of<Impl>() & RECOIL_FLAG_PARALLEL_POLICY) != 0;
}

// Bridges a C++ class to the C function table. Steps of disturbances,
// triggers and controllers may run concurrently on disjoint ranges, so they
// are called through a const pointer: a step() that mutates the instance
// does not compile.
template <class Impl, recoil_plugin_kind Kind, const recoil_config_key* Keys, uint32_t KeyCount>
struct Adapter {
  static void* create(const recoil_config* config, const recoil_setup* setup, recoil_error* error) {
    try {
      if (!config || config->count != KeyCount) {
      write_error(error, "host passed a configuration that does not match the declared keys");
      return nullptr;
    }
    return new Impl(Config(*config, Keys, KeyCount), *setup);
    } catch (const std::exception& e) {
      write_error(error, e.what());
    } catch (...) {
      write_error(error, "unknown exception in create()");
    }
    return nullptr;
  }
  static void destroy(void* instance) { delete static_cast<Impl*>(instance); }
  static int reset(void* instance, const recoil_batch* batch, const uint32_t* env_index, uint32_t n,
                   recoil_error* error) {
    try {
      static_cast<Impl*>(instance)->reset(*batch, env_index, n);
      return 0;
    } catch (const std::exception& e) {
      write_error(error, e.what());
    } catch (...) {
      write_error(error, "unknown exception in reset()");
    }
    return 1;
  }
  static int step(void* instance, const recoil_batch* batch, recoil_error* error) {
    try {
      if constexpr (steps_concurrently<Impl, Kind>())
        static_cast<const Impl*>(instance)->step(*batch);
      else
        static_cast<Impl*>(instance)->step(*batch);
      return 0;
    } catch (const std::exception& e) {
      write_error(error, e.what());
    } catch (...) {
      write_error(error, "unknown exception in step()");
    }
    return 1;
  }
};

// Clamp helper used by several plugins.
inline double clamp(double value, double lo, double hi) { return value < lo ? lo : (value > hi ? hi : value); }

}  // namespace recoil::sdk

#define RECOIL_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

// Declares the two exported symbols of a plugin library. KEYS must be an array
// with static storage (the descriptor points at it).
#define RECOIL_PLUGIN(IMPL, KIND, NAME, VERSION, SUMMARY, KEYS, STATE_DOUBLES) \
  RECOIL_PLUGIN_WITH_KEYS(IMPL, KIND, NAME, VERSION, SUMMARY, KEYS, sizeof(KEYS) / sizeof(KEYS[0]), STATE_DOUBLES)

// The same for a plugin that takes no configuration.
#define RECOIL_PLUGIN_NO_CONFIG(IMPL, KIND, NAME, VERSION, SUMMARY, STATE_DOUBLES) \
  RECOIL_PLUGIN_WITH_KEYS(IMPL, KIND, NAME, VERSION, SUMMARY, nullptr, 0, STATE_DOUBLES)

#define RECOIL_PLUGIN_WITH_KEYS(IMPL, KIND, NAME, VERSION, SUMMARY, KEYS, KEY_COUNT, STATE_DOUBLES) \
  RECOIL_PLUGIN_EXPORT uint32_t recoil_plugin_abi_version(void) { return RECOIL_ABI_VERSION; }     \
  RECOIL_PLUGIN_EXPORT const recoil_plugin* recoil_plugin_entry(void) {                            \
    using AdapterT = ::recoil::sdk::Adapter<IMPL, KIND, KEYS, KEY_COUNT>;                                \
    static const recoil_plugin descriptor = {                                                      \
        RECOIL_ABI_VERSION, sizeof(recoil_plugin), KIND,   NAME, VERSION,                          \
        SUMMARY,            KEYS,                  KEY_COUNT, STATE_DOUBLES, ::recoil::sdk::flags_of<IMPL>(), \
        &AdapterT::create,  &AdapterT::destroy,    &AdapterT::reset, &AdapterT::step};             \
    return &descriptor;                                                                            \
  }
