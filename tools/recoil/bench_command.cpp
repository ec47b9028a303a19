// `recoil bench`: the rates measured by core/src/pipeline/bench.cpp, printed
// as a table against the whole stack.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/bench.hpp"

namespace recoil::cli {

namespace {

int bench(const pipeline::BenchOptions& options) {
  try {
    const pipeline::BenchResult r = pipeline::run_bench(options, [](const pipeline::BenchPlan& p) {
      std::printf("recoil bench: %u environments, %u policy steps, %u physics sub-steps of %g s, %u threads\n", p.envs,
                  p.steps, p.physics_substeps, p.physics_dt_s, p.threads);
    });
    std::printf("\n%-48s %14s %12s %16s\n", "", "env steps/s", "vs stack", "CPU ns/env step");
    auto row = [&](const char* name, const pipeline::BenchRate& rate) {
      std::printf("%-48s %14.3e %12.2f %16.1f\n", name, rate.env_steps_per_s,
                  rate.env_steps_per_s / r.stack.env_steps_per_s, rate.cpu_ns_per_env_step);
    };
    row("whole stack (classical policy, plugins, Bullet)", r.stack);
    row("raw Bullet stepping, same bodies", r.raw_bullet);
    row("plain Eigen rigid-body integrator", r.plain);
    std::printf("\nstack cost relative to raw Bullet: %.2fx wall, %.2fx CPU time (median of %d repetitions each)\n",
                r.raw_bullet.env_steps_per_s / r.stack.env_steps_per_s,
                r.stack.cpu_ns_per_env_step / r.raw_bullet.cpu_ns_per_env_step, options.repetitions);
    if (r.has_scaling)
      std::printf("two-thread scaling of the whole stack: %.3e env steps/s on 2 threads = %.2fx the %.3e on 1 "
                  "(CPU ns/env step %.1f on 2, %.1f on 1)\n",
                  r.two_threads.env_steps_per_s, r.two_threads.env_steps_per_s / r.one_thread.env_steps_per_s,
                  r.one_thread.env_steps_per_s, r.two_threads.cpu_ns_per_env_step, r.one_thread.cpu_ns_per_env_step);
    if (!r.plugins.empty()) {
      std::printf("each plugin alone on the %u environments' batch, one thread (wall ns per environment and call):\n",
                  r.plan.envs);
      for (const auto& p : r.plugins) std::printf("  %-40s %8.2f\n", p.label.c_str(), p.ns_per_env);
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("bench", e.what());
    return 1;
  }
}

}  // namespace

Command register_bench(CLI::App& app) {
  auto options = std::make_shared<pipeline::BenchOptions>();
  auto* cmd = app.add_subcommand("bench", "Environment steps per second: whole stack vs raw Bullet vs a plain integrator");
  cmd->add_option("file", options->scenario_file, "Scenario (default: built-in defaults)");
  cmd->add_option("--envs", options->envs, "Environments")->capture_default_str();
  cmd->add_option("--steps", options->steps, "Policy steps to time")->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
  add_set_option(*cmd, options->overrides);
  return {cmd, [options] { return bench(*options); }, false};
}

}  // namespace recoil::cli
