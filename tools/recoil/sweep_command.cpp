// `recoil sweep` runs a sweep's jobs (train, then evaluate under the paper's
// protocol) as parallel local processes, skipping finished jobs; --shard I/N
// runs one share; --emit-slurm writes a job-array script whose task i runs
// shard i/N. `recoil report DIR` collects a finished sweep into tables of
// mean ± standard deviation over seeds. The work: core/src/pipeline/sweep*.cpp.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "recoil/pipeline/sweep_report.hpp"
#include "recoil/pipeline/sweep_run.hpp"

namespace recoil::cli {

int sweep(const SweepArgs& args) {
  try {
    pipeline::SweepPlan plan = pipeline::plan_sweep(args.file, {args.out_dir, args.parallel});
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

int report(const std::string& sweep_dir, const std::string& out_option, bool require_complete) {
  try {
    const pipeline::SweepReport r = pipeline::write_sweep_report(
        sweep_dir, out_option,
        [](const std::string& line) { std::fprintf(stderr, "recoil report: warning: %s\n", line.c_str()); },
        [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    const std::string out_dir = out_option.empty() ? sweep_dir : out_option;
    std::printf("%s\n%s; %zu not finished, %zu unreadable left out -> %s/report.md%s%s\n", r.table.c_str(),
                r.coverage.c_str(), r.missing, r.unreadable, out_dir.c_str(), r.figure.empty() ? "" : ", ",
                r.figure.c_str());
    if (require_complete && !r.complete) {
      print_error("report", sweep_dir + ": incomplete: " + r.coverage + " finished and readable (--require-complete)");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("report", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
