// `recoil sweep` runs a sweep's jobs (train, then evaluate under the paper's
// protocol) as parallel local processes, skipping finished jobs; --shard I/N
// runs one share; --emit-slurm writes a job-array script whose task i runs
// shard i/N. The work: core/src/pipeline/sweep_run.cpp.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/sweep_run.hpp"
#ifdef RECOIL_WITH_TORCH
#include "recoil/learning/train_config.hpp"
#endif

namespace recoil::cli {

namespace {

struct SweepArgs {
  std::string file;
  std::string out_dir;    // empty: runs/<sweep name>
  std::string shard;      // "I/N"
  unsigned parallel = 0;  // 0: the sweep file's value
  bool emit_slurm = false, dry_run = false;
  bool shard_given = false;  // --shard '' is refused, not read as "every job"
};

int sweep(const SweepArgs& args) {
  try {
    if (args.shard_given && args.shard.empty()) throw std::invalid_argument("--shard '': expected I/N with 0 <= I < N, e.g. 3/30");
    pipeline::SweepRunOptions options{args.out_dir, args.parallel, args.shard, {}};
#ifdef RECOIL_WITH_TORCH
    // [train] is read as `recoil train` reads it: a key the jobs' training would refuse fails here.
    options.check_train = [](const Scenario& scenario) { learning::read_train_config(scenario); };
#endif
    pipeline::SweepPlan plan = pipeline::plan_sweep(args.file, options);
    const std::string recoil = std::filesystem::read_symlink("/proc/self/exe").string();
    if (args.emit_slurm) {
      const std::string script = pipeline::write_slurm_script(plan, recoil);
      std::printf("wrote %s (%zu array tasks): sbatch %s\n", script.c_str(), plan.all.size(), script.c_str());
      return 0;
    }
    pipeline::select_jobs(plan, args.shard);
    std::printf("sweep %s: %zu jobs (%zu in this share), %zu already done, %zu to run, %u at a time -> %s\n",
                plan.sweep.name.c_str(), plan.all.size(), plan.share.size(), plan.share.size() - plan.todo.size(),
                plan.todo.size(), plan.parallel, plan.out_dir.c_str());
    std::fflush(stdout);  // before the progress lines on stderr, also when stdout is a file
    if (args.dry_run) {
      for (const auto& line : pipeline::pending_job_commands(plan, recoil)) std::printf("%s\n", line.c_str());
      return 0;
    }
    const pipeline::SweepTally tally = pipeline::run_sweep_jobs(plan, recoil, [&](const pipeline::JobProgress& p) {
      std::fprintf(stderr, "%s\n", pipeline::job_progress_line(plan, p).c_str());
    });
    const pipeline::SweepEnd end = pipeline::sweep_end(plan, tally);
    if (!end.interrupted.empty()) std::fprintf(stderr, "%s\n", end.interrupted.c_str());
    for (const auto& error : end.errors) print_error("sweep", error);
    if (end.exit_code == 0)
      std::printf("sweep %s: all jobs done; `recoil report %s` for the tables\n", plan.sweep.name.c_str(),
                  plan.out_dir.c_str());
    return end.exit_code;
  } catch (const std::exception& e) {
    print_error("sweep", e.what());
    return 1;
  }
}

}  // namespace

Command register_sweep(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep", "Train and evaluate a grid of jobs (kind × seed, H × T_t × seed)");
  cmd->add_option("file", args->file, "Sweep TOML file")->required();
  cmd->add_option("--out", args->out_dir, "Sweep folder (default runs/<name>)");
  cmd->add_option("--shard", args->shard, "Run share I of N (I/N): job index % N == I")
      ->each([args](const std::string&) { args->shard_given = true; });
  cmd->add_option("--parallel", args->parallel, "Processes at once (default: the sweep file's)");
  cmd->add_flag("--emit-slurm", args->emit_slurm, "Write DIR/sweep.sbatch, one array task per job");
  cmd->add_flag("--dry-run", args->dry_run, "List the commands of the jobs still to run");
  return {cmd, [args] { return sweep(*args); }, false};
}

}  // namespace recoil::cli
