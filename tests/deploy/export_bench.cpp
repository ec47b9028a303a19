// Batch-1 inference time of an exported policy: recoil_policy_act() of the
// generated C (compiled -O2 by the system C compiler, as a flight controller
// build would), the exported plugin and the libtorch `mlp` plugin, each
// stepping one environment, for the shipped 2 × 64 policy and a 3 × 256 one
// (the paper's size; random weights: the time does not depend on them).
//   build/tests/deploy/export_bench [--quick]   (--quick: 2 × 64 only, short blocks)
// Prints the median over blocks of the mean CPU time per call, in ns.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <ATen/ATen.h>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/utils.h>

#include "deploy_support.hpp"
#include "recoil/deploy/export.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/testing/plugin_fixture.hpp"

namespace {

struct Timing {
  double median_ns = 0, min_ns = 0;
};

// This thread's CPU time: the machine is shared, and time spent descheduled
// is not the policy's.
double thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
}

// `call(k)` timed in `blocks` blocks of about `block_ms` each (the calls per
// block calibrated first); the median and the minimum of the mean per call.
template <class F>
Timing time_per_call(F&& call, int blocks, double block_ms) {
  int calls = 16;
  for (;;) {  // calibrate (and warm up)
    const double start = thread_cpu_ns();
    for (int k = 0; k < calls; ++k) call(k);
    const double elapsed = thread_cpu_ns() - start;
    if (elapsed > 0.2 * block_ms * 1e6 || calls > (1 << 24)) {
      calls = std::max(16, static_cast<int>(calls * block_ms * 1e6 / elapsed));
      break;
    }
    calls *= 4;
  }
  std::vector<double> per_call;
  for (int b = 0; b < blocks; ++b) {
    const double start = thread_cpu_ns();
    for (int k = 0; k < calls; ++k) call(k);
    per_call.push_back((thread_cpu_ns() - start) / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  return {per_call[per_call.size() / 2], per_call.front()};
}

// A 3 × 256 policy with the shipped IT-Policy's normaliser and scaling.
std::string wide_policy(const std::string& folder) {
  using namespace recoil::learning;
  PolicyFile shipped = load_policy_file(recoil::test::source_path("scenarios/policies/it_policy.pt"));
  PolicyDescription d = shipped.description;
  d.hidden_sizes = {256, 256, 256};
  d.trained_on = "random weights for timing (export_bench)";
  Mlp actor(d.observation_size, d.hidden_sizes, d.action_size, d.activation);
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(7);
  actor->initialize(generator, 1.0);
  const std::string path = folder + "/wide_3x256.pt";
  save_policy_file(path, d, actor, shipped.observation_mean, shipped.observation_variance);
  return path;
}

// One environment stepped through a policy plugin, the observation cycling over real ones.
Timing time_plugin(const std::string& library, const std::string& policy_file,
                   const recoil::test::RolloutSamples& samples, int blocks, double block_ms) {
  recoil::testing::PluginFixture fx(library, 1);
  if (!policy_file.empty()) {
    fx.set_text("file", policy_file);
    fx.set("threads", 1);
  }
  fx.create();
  fx.reset_all();
  const double dt = fx.setup().policy_dt_s;
  const size_t n = samples.observation_size, count = samples.count();
  return time_per_call(
      [&](int k) {
        std::memcpy(fx.observation.data(), &samples.observations[(k % count) * n], n * sizeof(float));
        fx.step(dt);
      },
      blocks, block_ms);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int blocks = quick ? 5 : 31;
  const double block_ms = quick ? 2 : 20;
  torch::set_num_threads(1);
  try {
    const std::string folder = recoil::test::scratch_folder("export_bench");
    // Real observations: the IT-Policy flying its training scenario.
    const std::string it_policy = recoil::test::source_path("scenarios/policies/it_policy.pt");
    const recoil::test::RolloutSamples samples =
        recoil::test::mlp_rollout(recoil::test::source_path("scenarios/train_it_policy.toml"), it_policy, 64,
                                  {"scenario.envs=16", "scenario.threads=1"});

    std::printf("batch-1 inference, ns of thread CPU time per call (median of %d blocks of ~%.0f ms; min in brackets), "
                "one thread\n", blocks, block_ms);
    std::printf("| network | exported C, recoil_policy_act (-O2) | exported C as a plugin | libtorch, mlp plugin |\n"
                "|---|---|---|---|\n");
    std::vector<std::pair<std::string, std::string>> policies = {{"2 × 64 (it_policy.pt)", it_policy}};
    if (!quick) policies.push_back({"3 × 256 (random weights)", wide_policy(folder)});  // --quick: the test's smoke run
    for (const auto& [label, file] : policies) {
      const std::string dir = folder + "/" + recoil::deploy::default_plugin_name(file);
      recoil::deploy::ExportRequest request;
      request.policy_file = file;
      request.out_dir = dir;
      request.formats = {recoil::deploy::ExportFormat::c};
      const recoil::deploy::ExportReport report = recoil::deploy::export_policy(request);
      const recoil::test::CompiledPolicy compiled(dir, "-O2");
      const auto act = compiled.function();
      const size_t n = samples.observation_size, count = samples.count();
      float action[3];
      volatile float sink = 0;
      const Timing c = time_per_call(
          [&](int k) {
            act(&samples.observations[(k % count) * n], action);
            sink = sink + action[0];
          },
          blocks, block_ms);
      // The same C behind the plugin ABI, built as the exported CMakeLists.txt does (-O2 here too).
      const std::string plugin = dir + "/policy_" + report.plugin_name + ".so";
      recoil::test::run_or_throw(std::string(RECOIL_C_COMPILER) + " -std=c99 -O2 -fPIC -fvisibility=hidden -c '" + dir +
                                 "/recoil_policy.c' -o '" + dir + "/recoil_policy.o' && " RECOIL_CXX_COMPILER " -std=c++20 -O2 -fPIC -shared "
                                 "-fvisibility=hidden -I'" + recoil::test::source_path("core/include") + "' '" + dir +
                                 "/recoil_policy_plugin.cpp' '" + dir + "/recoil_policy.o' -o '" + plugin + "' -lm");
      const Timing exported = time_plugin(plugin, "", samples, blocks, block_ms);
      const Timing torch_mlp =
          time_plugin(std::string(RECOIL_PLUGIN_DIR) + "/policy_mlp.so", file, samples, blocks, block_ms);
      std::printf("| %s | %.0f (%.0f) | %.0f (%.0f) | %.0f (%.0f) |\n", label.c_str(), c.median_ns, c.min_ns,
                  exported.median_ns, exported.min_ns, torch_mlp.median_ns, torch_mlp.min_ns);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_bench: error: %s\n", e.what());
    return 1;
  }
}
