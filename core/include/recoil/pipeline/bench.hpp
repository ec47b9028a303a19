// `recoil bench`: environment steps per second of the whole stack (classical
// policy, all plugins, Bullet), beside raw Bullet stepping of the same bodies
// and a plain Eigen rigid-body integrator, on the same threads, in one run;
// and the stack on one thread against two.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace recoil::pipeline {

// What to time: everything, or one part once (no repetitions, no two-thread
// run), so that an instruction counter sees that part alone
// (tests/physics/hot_loop_bench.cpp).
enum class BenchPart { all, stack, raw_bullet };

struct BenchOptions {
  std::string scenario_file;           // empty: the built-in defaults with training-like initial states
  std::vector<std::string> overrides;  // --set
  uint32_t envs = 1024;
  uint32_t steps = 2000;    // policy steps timed per repetition
  uint32_t threads = 0;     // 0: all cores
  int repetitions = 3;      // each rate is the median over this many
  BenchPart only = BenchPart::all;
};

// What is measured, known before the timing starts.
struct BenchPlan {
  uint32_t envs = 0, steps = 0, physics_substeps = 0, threads = 0;
  double physics_dt_s = 0;
};

// Wall-clock rate and CPU time (user + system, every thread) per environment
// step, each the median over the repetitions: on a shared machine the CPU
// time is the steadier of the two.
struct BenchRate {
  double env_steps_per_s = 0;
  double cpu_ns_per_env_step = 0;
};

struct BenchResult {
  BenchPlan plan;
  BenchPart only = BenchPart::all;  // the rates not timed are 0
  BenchRate stack;       // on plan.threads
  BenchRate raw_bullet;  // the same bodies in the same states, the hover force, plan.threads
  BenchRate plain;       // Newton–Euler with semi-implicit Euler, plan.threads
  bool has_scaling = false;       // envs >= 2: the stack measured on 1 and on 2 threads
  BenchRate one_thread, two_threads;
  // Each of the stack's plugins alone on the whole batch after the run
  // (VecEnv::time_plugins), median over the repetitions; `all` only.
  struct PluginCost {
    std::string label;
    double ns_per_env = 0;
  };
  std::vector<PluginCost> plugins;
};

// Throws (ScenarioError, std::exception) on a bad scenario or option;
// `on_plan` is called once the scenario is read, before the timing.
BenchResult run_bench(const BenchOptions& options, const std::function<void(const BenchPlan&)>& on_plan = {});

}  // namespace recoil::pipeline
