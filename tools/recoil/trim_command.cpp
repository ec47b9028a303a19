// trim: a policy file trimmed at hover (core/learning/hover_trim.hpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "recoil/learning/hover_trim.hpp"

namespace recoil::cli {

namespace {

struct TrimArgs {
  std::string policy_file;
  std::string out_file;
};

int trim_policy(const TrimArgs& args) {
  try {
    if (std::filesystem::weakly_canonical(args.policy_file) == std::filesystem::weakly_canonical(args.out_file))
      throw std::invalid_argument("--out " + args.out_file + ": the policy itself; write the trimmed one beside it");
    const learning::PolicyFile policy = learning::load_policy_file(args.policy_file);
    const learning::PolicyFile trimmed = learning::trimmed_at_hover(policy);
    learning::save_policy_file(args.out_file, trimmed.description, trimmed.actor, trimmed.observation_mean,
                               trimmed.observation_variance);
    const auto before = learning::hover_action(policy), after = learning::hover_action(trimmed);
    std::printf("%s: mean action at hover (thrust, rate x, rate y; normalised) %.6f %.6f %.6f -> %.2g %.2g %.2g\n",
                args.policy_file.c_str(), before[0], before[1], before[2], after[0], after[1], after[2]);
    std::printf("  %s\n", args.out_file.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("trim", e.what());
    return 1;
  }
}

}  // namespace

Command register_trim(CLI::App& app) {
  auto args = std::make_shared<TrimArgs>();
  auto* cmd = app.add_subcommand(
      "trim", "Trim a policy.pt at hover: its mean action at the exact hover state becomes the hover action");
  cmd->add_option("policy", args->policy_file, "Policy file written by recoil train")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_file, "The trimmed policy file to write")->required();
  return {cmd, [args] { return trim_policy(*args); }, false};
}

}  // namespace recoil::cli
