// One part of `recoil bench` timed once, alone in its process, on one thread,
// for an instruction counter (a build without libtorch, which valgrind runs):
//   valgrind --tool=callgrind build/tests/physics/hot_loop_bench stack 1024 200
// minus the same with 100 steps, divided by 100 × 1024, is the stack's
// instructions per env step; "raw" the same for raw Bullet stepping the same
// bodies (core/src/pipeline/bench.cpp, BenchPart).
//   hot_loop_bench stack|raw [ENVS = 1024] [STEPS = 100]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "recoil/pipeline/bench.hpp"

int main(int argc, char** argv) {
  const std::string part = argc > 1 ? argv[1] : "";
  if (part != "stack" && part != "raw") {
    std::fprintf(stderr, "usage: hot_loop_bench stack|raw [ENVS] [STEPS]\n");
    return 2;
  }
  setenv("RECOIL_PLUGIN_PATH", RECOIL_PLUGIN_DIR, 0);  // the build's plugins unless told otherwise
  recoil::pipeline::BenchOptions options;
  options.only = part == "stack" ? recoil::pipeline::BenchPart::stack : recoil::pipeline::BenchPart::raw_bullet;
  options.envs = argc > 2 ? static_cast<uint32_t>(std::atoi(argv[2])) : 1024;
  options.steps = argc > 3 ? static_cast<uint32_t>(std::atoi(argv[3])) : 100;
  options.threads = 1;
  try {
    const recoil::pipeline::BenchResult r = recoil::pipeline::run_bench(options);
    const recoil::pipeline::BenchRate& rate = part == "stack" ? r.stack : r.raw_bullet;
    std::printf("%s: %u environments, %u steps, %.3e env steps/s, CPU %.1f ns/env step (one run)\n", part.c_str(),
                r.plan.envs, r.plan.steps, rate.env_steps_per_s, rate.cpu_ns_per_env_step);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hot_loop_bench: error: %s\n", e.what());
    return 1;
  }
}
