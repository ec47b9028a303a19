// `recoil identify LOG.ulg`: what a scenario needs, from a flight log
// (core/src/px4/identify.cpp); --out writes it as a scenario fragment,
// --topics lists the log's subscriptions instead.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/px4/identify.hpp"

namespace recoil::cli {

namespace {

struct IdentifyArgs {
  std::string log;
  std::string out;  // "" or the fragment's file
  px4::IdentifyOptions options;
  bool topics = false;
};

int identify(const IdentifyArgs& args) {
  try {
    const px4::UlogFile log = px4::read_ulog(args.log);
    if (args.topics) {  // "msg_id name multi_id count", as tests/ulog/foxglove_topics.mjs prints them
      std::vector<const px4::UlogTopic*> topics;
      for (const auto& t : log.topics) topics.push_back(&t);
      std::sort(topics.begin(), topics.end(), [](auto* a, auto* b) { return a->msg_id < b->msg_id; });
      for (const auto* t : topics) std::printf("%u %s %u %zu\n", t->msg_id, t->name.c_str(), t->multi_id, t->count());
      std::printf("logs %zu\n", log.log_lines.size());
      return 0;
    }
    const px4::Identification id = px4::identify(log, args.options);
    std::fputs(px4::identification_report(id).c_str(), stdout);
    if (!args.out.empty()) {
      OutputFile fragment(args.out);
      fragment.stream() << px4::scenario_fragment(id, args.options);
      fragment.commit();
      std::printf("-> %s\n", args.out.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("identify", e.what());
    return 1;
  }
}

}  // namespace

Command register_identify(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  auto* cmd = app.add_subcommand("identify", "Estimate hover thrust, IMU noise, rate response and shots from a flight log (.ulg)");
  cmd->add_option("log", args->log, "PX4 ULog file (a real flight or recoil rollout --ulog)")->required();
  cmd->add_option("--out", args->out, "Write the estimates as a scenario fragment (TOML)");
  cmd->add_option("--mass", args->options.mass_kg, "Airframe mass in kg: gives the thrust coefficient and the impulse in N s")
      ->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--max-rotor-speed", args->options.max_rotor_speed_rad_s, "Ω̄ in rad/s, for the thrust coefficient")
      ->capture_default_str()->check(CLI::Range(1.0, 1e5));
  cmd->add_option("--rotors", args->options.rotor_count, "Rotor count N")->capture_default_str()->check(CLI::Range(1u, 16u));
  cmd->add_option("--policy-dt", args->options.policy_dt_s, "Policy step in s, for action.latency_steps")
      ->capture_default_str()->check(CLI::Range(1e-4, 1.0));
  cmd->add_flag("--topics", args->topics, "List the log's subscriptions and message counts, and its logged lines");
  return {cmd, [args] { return identify(*args); }, false};
}

}  // namespace recoil::cli
