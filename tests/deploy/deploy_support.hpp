// What the deploy tests and the benchmark share: observations from real
// rollouts with the libtorch (`mlp` plugin) actions for them, and an exported
// recoil_policy.c compiled by the system C compiler and loaded with dlopen.
#pragma once

#include <dlfcn.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/vec_env.hpp"

#ifndef RECOIL_PLUGIN_DIR
#error "RECOIL_PLUGIN_DIR must name the folder of the built plugin libraries"
#endif
#ifndef RECOIL_C_COMPILER
#error "RECOIL_C_COMPILER must name the C compiler"
#endif
#ifndef RECOIL_SOURCE_DIR
#error "RECOIL_SOURCE_DIR must name the source tree"
#endif

namespace recoil::test {

inline std::string source_path(const std::string& relative) { return std::string(RECOIL_SOURCE_DIR) + "/" + relative; }

// Observations met by a policy flying a scenario, each with the action the
// `mlp` plugin (libtorch) chose for it.
struct RolloutSamples {
  uint32_t observation_size = 0;
  std::vector<float> observations;  // [count][observation_size]
  std::vector<float> actions;       // [count][3]
  size_t count() const { return actions.size() / 3; }
};

// Flies `policy_file` with the mlp plugin on `scenario_file` (+ overrides) for
// `steps` policy steps in every environment; episodes restart as they end.
inline RolloutSamples mlp_rollout(const std::string& scenario_file, const std::string& policy_file, uint32_t steps,
                                  std::vector<std::string> overrides = {}) {
  overrides.push_back("policy.plugin=\"mlp\"");
  overrides.push_back("policy.config.file=\"" + policy_file + "\"");
  const Scenario scenario = load_scenario(scenario_file, overrides);
  PluginRegistry registry({RECOIL_PLUGIN_DIR});
  VecEnv env(scenario, registry);
  env.reset_all();
  RolloutSamples samples;
  samples.observation_size = env.observation_size();
  for (uint32_t step = 0; step < steps; ++step) {
    env.act();
    const EnvBuffers& b = env.buffers();
    samples.observations.insert(samples.observations.end(), b.observation.begin(), b.observation.end());
    samples.actions.insert(samples.actions.end(), b.action.begin(), b.action.end());
    env.step();
  }
  return samples;
}

// A fresh folder under the system temp dir.
inline std::string scratch_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "recoil_deploy_tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline void run_or_throw(const std::string& command) {
  if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
}

// DIR/recoil_policy.c compiled as C99 (warnings are errors) into a shared
// library and loaded: the exported code exactly as written.
class CompiledPolicy {
 public:
  using ActFn = void (*)(const float*, float*);

  explicit CompiledPolicy(const std::string& export_dir, const std::string& optimisation = "-O2") {
    const std::string library = export_dir + "/recoil_policy_test.so";
    run_or_throw(std::string(RECOIL_C_COMPILER) + " -std=c99 -pedantic -Wall -Wextra -Werror " + optimisation +
                 " -fPIC -shared -o '" + library + "' '" + export_dir + "/recoil_policy.c' -lm");
    handle_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) throw std::runtime_error("dlopen " + library + ": " + dlerror());
    act_ = reinterpret_cast<ActFn>(dlsym(handle_, "recoil_policy_act"));
    if (!act_) throw std::runtime_error(library + ": no recoil_policy_act");
  }
  ~CompiledPolicy() {
    if (handle_) dlclose(handle_);
  }
  CompiledPolicy(const CompiledPolicy&) = delete;
  CompiledPolicy& operator=(const CompiledPolicy&) = delete;

  void act(const float* observation, float* action) const { act_(observation, action); }
  ActFn function() const { return act_; }

 private:
  void* handle_ = nullptr;
  ActFn act_ = nullptr;
};

}  // namespace recoil::test
