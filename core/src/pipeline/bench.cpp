// `recoil bench`'s measurements (recoil/pipeline/bench.hpp).
#include "recoil/pipeline/bench.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <vector>

#include <sys/resource.h>

#include <Eigen/Geometry>

#include "recoil/core/bullet_world.hpp"
#include "recoil/core/plugin_library.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/thread_pool.hpp"
#include "recoil/core/vec_env.hpp"

namespace recoil::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

// User + system CPU time of the whole process (every thread), s.
double process_cpu_s() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

using Rate = BenchRate;

Rate median_rate(uint64_t env_steps, const std::function<void()>& run, int repetitions) {
  std::vector<double> rates, cpu;
  for (int r = 0; r < repetitions; ++r) {
    const double cpu_start = process_cpu_s();
    const auto start = Clock::now();
    run();
    rates.push_back(env_steps / std::chrono::duration<double>(Clock::now() - start).count());
    cpu.push_back(1e9 * (process_cpu_s() - cpu_start) / env_steps);
  }
  std::sort(rates.begin(), rates.end());
  std::sort(cpu.begin(), cpu.end());
  return {rates[rates.size() / 2], cpu[cpu.size() / 2]};
}

struct Ranges {
  std::vector<std::pair<uint32_t, uint32_t>> chunks;  // first, count
  Ranges(uint32_t n, uint32_t threads) {
    for (uint32_t t = 0; t < threads; ++t) {
      const uint32_t first = static_cast<uint32_t>(uint64_t(n) * t / threads);
      chunks.emplace_back(first, static_cast<uint32_t>(uint64_t(n) * (t + 1) / threads) - first);
    }
  }
};

// The reference the stack is measured against: Newton–Euler with
// semi-implicit Euler, as Bullet integrates a floating base.
struct PlainIntegrator {
  std::vector<Eigen::Vector3d> p, v, w;
  std::vector<Eigen::Quaterniond> q;
  explicit PlainIntegrator(uint32_t n) : p(n, Eigen::Vector3d::Zero()), v(n, Eigen::Vector3d::Zero()), w(n, Eigen::Vector3d::Zero()), q(n, Eigen::Quaterniond::Identity()) {}
  void step(uint32_t first, uint32_t count, const AirframeParams& a, double dt) {
    const Eigen::Vector3d J(a.inertia_kg_m2[0], a.inertia_kg_m2[1], a.inertia_kg_m2[2]);
    const Eigen::Vector3d g(0, 0, -a.gravity_m_s2);
    for (uint32_t i = first; i < first + count; ++i) {
      const Eigen::Vector3d thrust = q[i] * Eigen::Vector3d(0, 0, a.mass_kg * a.gravity_m_s2);
      v[i] += (thrust / a.mass_kg + g) * dt;
      p[i] += v[i] * dt;
      const Eigen::Vector3d torque = Eigen::Vector3d::Zero() - w[i].cross(J.cwiseProduct(w[i]));
      w[i] += torque.cwiseQuotient(J) * dt;
      const Eigen::Quaterniond dq(0, w[i].x() * dt * 0.5, w[i].y() * dt * 0.5, w[i].z() * dt * 0.5);
      q[i].coeffs() += (q[i] * dq).coeffs();
      q[i].normalize();
    }
  }
};

RigidBodyState env_state(const VecEnv& env, uint32_t e) {
  const EnvBuffers& b = env.buffers();
  RigidBodyState s;
  for (int k = 0; k < 3; ++k) s.position_m[k] = b.position_m[3 * e + k];
  for (int k = 0; k < 3; ++k) s.velocity_m_s[k] = b.velocity_m_s[3 * e + k];
  for (int k = 0; k < 4; ++k) s.attitude_wxyz[k] = b.attitude_wxyz[4 * e + k];
  for (int k = 0; k < 3; ++k) s.body_rate_rad_s[k] = b.body_rate_rad_s[3 * e + k];
  return s;
}

}  // namespace

BenchResult run_bench(const BenchOptions& args, const std::function<void(const BenchPlan&)>& on_plan) {
  // Without a file: the defaults with training-like initial states, so the
  // airframes tilt and turn as they do in training, not just hang level.
  std::vector<std::string> overrides;
  if (args.scenario_file.empty())
    overrides = {"initial.position_m=[0.5, 0.5, 0.5]", "initial.velocity_m_s=[0.5, 0.5, 0.5]",
                 "initial.attitude_rad=[0.3, 0.3, 0.3]", "initial.body_rate_rad_s=[0.5, 0.5, 0.5]"};
  overrides.insert(overrides.end(), args.overrides.begin(), args.overrides.end());
  overrides.push_back("scenario.envs=" + std::to_string(args.envs));
  overrides.push_back("scenario.threads=" + std::to_string(args.threads));
  const Scenario scenario = args.scenario_file.empty() ? parse_scenario("", "<defaults>", overrides)
                                                       : load_scenario(args.scenario_file, overrides);
  const uint32_t n = scenario.num_envs;
  const uint32_t threads = std::min(resolve_thread_count(scenario.threads), n);
  const uint64_t env_steps = uint64_t(n) * args.steps;
  const double dt = scenario.timing.physics_dt_s();
  const uint32_t substeps = scenario.timing.physics_substeps;
  BenchResult result;
  result.plan = {n, args.steps, substeps, threads, dt};
  result.only = args.only;
  const bool all = args.only == BenchPart::all;
  const int repetitions = all ? args.repetitions : 1;
  const uint32_t stack_steps = all || args.only == BenchPart::stack ? args.steps : 0;
  if (on_plan) on_plan(result.plan);

  PluginRegistry registry(scenario.plugin_search_path);
  // The stack on `stack_threads` threads, from the same initial states.
  auto stack_rate = [&](uint32_t stack_threads, std::unique_ptr<VecEnv>* keep) {
    Scenario on_threads = scenario;
    on_threads.threads = stack_threads;
    auto env = std::make_unique<VecEnv>(on_threads, registry, true);
    env->reset_all();
    const Rate rate = median_rate(env_steps, [&] {
      for (unsigned k = 0; k < stack_steps; ++k) {
        env->act();
        env->step();
      }
    }, repetitions);
    if (keep) *keep = std::move(env);
    return rate;
  };
  std::unique_ptr<VecEnv> stack_env;
  const Rate stack = stack_rate(threads, &stack_env);
  const VecEnv& env = *stack_env;
  // Two-thread scaling: the stack on two threads against one (whatever --threads says).
  const uint32_t other_threads = threads == 1 ? 2 : 1;
  if (args.only == BenchPart::stack) {
    result.stack = stack;
    return result;
  }
  // --only raw: the stack was built and reset, not stepped; Bullet starts from its initial states.
  const Rate other = all && n >= 2 ? stack_rate(other_threads, nullptr) : stack;
  if (all) result.stack = stack;
  result.has_scaling = all && n >= 2;
  result.one_thread = threads == 1 ? stack : other;
  result.two_threads = threads == 2 ? stack : other;

  ThreadPool pool(threads);
  const Ranges ranges(n, threads);
  std::vector<std::unique_ptr<BulletWorld>> worlds;
  for (auto [first, count] : ranges.chunks) {
    worlds.push_back(std::make_unique<BulletWorld>(count, scenario.airframe.mass_kg, scenario.airframe.inertia_kg_m2,
                                                   scenario.airframe.gravity_m_s2));
    // The same bodies in the same states as the stack's (tilted, turning),
    // so Bullet takes the same integration paths in both measurements.
    for (uint32_t i = 0; i < count; ++i) worlds.back()->set_state(static_cast<int>(i), env_state(env, first + i));
  }
  const double weight_n = scenario.airframe.weight_n();
  result.raw_bullet = median_rate(env_steps, [&] {
    for (unsigned k = 0; k < args.steps; ++k)
      pool.run([&](uint32_t t) {
        BulletWorld& world = *worlds[t];
        for (uint32_t s = 0; s < substeps; ++s) {
          for (int i = 0; i < world.body_count(); ++i) world.apply(i, {0, 0, weight_n}, {0, 0, 0});
          world.step(dt);
        }
      });
  }, repetitions);
  if (!all) return result;

  // Each plugin alone: about as many calls as the run made, at least 20.
  std::vector<std::vector<VecEnv::PluginCost>> plugin_runs;
  for (int r = 0; r < repetitions; ++r) plugin_runs.push_back(stack_env->time_plugins(std::max(20u, args.steps / 10)));
  for (size_t p = 0; p < plugin_runs.front().size(); ++p) {
    std::vector<double> ns;
    for (const auto& run : plugin_runs) ns.push_back(run[p].ns_per_env);
    std::sort(ns.begin(), ns.end());
    result.plugins.push_back({plugin_runs.front()[p].label, ns[ns.size() / 2]});
  }

  PlainIntegrator plain(n);
  for (uint32_t i = 0; i < n; ++i) {
    const RigidBodyState s = env_state(env, i);
    plain.q[i] = Eigen::Quaterniond(s.attitude_wxyz[0], s.attitude_wxyz[1], s.attitude_wxyz[2], s.attitude_wxyz[3]);
    plain.w[i] = Eigen::Vector3d(s.body_rate_rad_s[0], s.body_rate_rad_s[1], s.body_rate_rad_s[2]);
  }
  result.plain = median_rate(env_steps, [&] {
    for (unsigned k = 0; k < args.steps; ++k)
      pool.run([&](uint32_t t) {
        for (uint32_t s = 0; s < substeps; ++s)
          plain.step(ranges.chunks[t].first, ranges.chunks[t].second, scenario.airframe, dt);
      });
  }, args.repetitions);

  return result;
}

}  // namespace recoil::pipeline
