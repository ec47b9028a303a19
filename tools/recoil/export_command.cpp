// export: a trained policy as C99 (with a PX4-module skeleton) and ONNX (core/deploy).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/deploy/export.hpp"

namespace recoil::cli {

namespace {

struct ExportArgs {
  std::string policy_file;
  std::string out_dir;
  std::vector<std::string> formats;  // "c", "onnx"; none: both
  std::string plugin_name;           // empty: from the policy file's name
  std::string scenario_file;         // the training scenario; empty: not in the header
  std::vector<std::string> overrides;  // its training's --set overrides
};

int export_policy(const ExportArgs& args) {
  try {
    deploy::ExportRequest request;
    request.policy_file = args.policy_file;
    request.out_dir = args.out_dir;
    request.plugin_name = args.plugin_name;
    request.scenario_file = args.scenario_file;
    request.scenario_overrides = args.overrides;
    for (const auto& format : args.formats) request.formats.push_back(deploy::parse_export_format(format));
    const deploy::ExportReport report = deploy::export_policy(request);
    write_provenance(args.out_dir, {});  // the build and the command line, beside the export

    const deploy::DensePolicy& p = report.policy;
    std::string shape = std::to_string(p.observation_size);
    for (const auto& layer : p.layers) shape += " -> " + std::to_string(layer.outputs);
    std::printf("%s: %s (%s), history_steps %lld, %s trigger, %g Hz\n", args.policy_file.c_str(), shape.c_str(),
                deploy::activation_name(p.activation), static_cast<long long>(p.history_steps),
                p.observes_trigger ? "observes the" : "no", 1.0 / p.policy_dt_s);
    if (report.training)
      std::printf("training scenario %s: %g kg, hover thrust %g N, %u rotors, T_t %g s, rate loop '%s' (in the header)\n",
                  report.training->scenario_file.c_str(), report.training->mass_kg, report.training->hover_thrust_n(),
                  report.training->rotor_count(), report.training->lead_time_s, report.training->controller.name.c_str());
    else
      std::printf("no --scenario: the header says the airframe, rate loop, T_t and trained ranges are not recorded\n");
    for (const auto& file : report.files)
      std::printf("  %s (%llu bytes)\n", file.path.c_str(), static_cast<unsigned long long>(file.bytes));
    for (const auto& file : report.files)
      if (file.path == (std::filesystem::path(args.out_dir) / "CMakeLists.txt").string())  // not px4_module/'s
        std::printf("plugin policy_%s.so: cmake -S %s -B %s/build -DCMAKE_PREFIX_PATH=<recoil prefix> && cmake --build %s/build\n",
                    report.plugin_name.c_str(), args.out_dir.c_str(), args.out_dir.c_str(), args.out_dir.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("export", e.what());
    return 1;
  }
}

}  // namespace

Command register_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export",
      "Export a policy.pt as C99 (recoil_policy.h/.c, plugin, CMakeLists.txt, px4_module/) and as ONNX (policy.onnx)");
  cmd->add_option("policy", args->policy_file, "Policy file written by recoil train")->required();
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  cmd->add_option("--format", args->formats, "c or onnx, repeatable (default: both)");
  cmd->add_option("--name", args->plugin_name, "Plugin name (default: the policy file's stem)");
  cmd->add_option("--scenario", args->scenario_file,
                  "The scenario the policy was trained in: its airframe, rate loop, T_t and ranges go into the header");
  add_set_option(*cmd, args->overrides);  // the --set overrides of the training, applied to --scenario
  return {cmd, [args] { return export_policy(*args); }, false};
}

}  // namespace recoil::cli
