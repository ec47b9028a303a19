#include "recoil/pipeline/sweep_run.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <toml++/toml.h>

#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/pipeline/child_process.hpp"

namespace recoil::pipeline {

namespace {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string space_separated(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : " ") + item;
  return out;
}

const char* outcome_text(JobOutcome outcome) {
  switch (outcome) {
    case JobOutcome::done: return "done";
    case JobOutcome::diverged: return "done (some evaluation episodes diverged)";
    case JobOutcome::failed: return "FAILED";
    case JobOutcome::interrupted: return "interrupted (resumable)";
    case JobOutcome::busy: return "skipped";
  }
  return "?";
}

}  // namespace

SweepPlan plan_sweep(const std::string& file, const SweepRunOptions& options) {
  SweepPlan plan{load_sweep(file), file, "", {}, {}, {}, 1};
  const SweepConfig& sweep = plan.sweep;
  plan.all = expand_sweep(sweep);
  check_sweep_jobs(sweep, options.check_train);  // before anything is written: a job must not fail on a cluster
  plan.share = plan.all;
  plan.out_dir = options.out_dir.empty() ? "runs/" + sweep.name : options.out_dir;
  plan.parallel = options.parallel ? options.parallel : sweep.parallel;
  if (!options.shard.empty()) parse_shard(options.shard);  // a bad --shard writes nothing
  check_output_folder(plan.out_dir);
  fs::create_directories(plan.out_dir);
  // Renamed into place: the tasks of a job array write it at the same time.
  OutputFile list((fs::path(plan.out_dir) / "jobs.csv").string());
  list.stream() << "index,id,train_scenario,seed,overrides,train_overrides\n";
  for (const auto& job : plan.all)
    list.stream() << job.index << ',' << job.id << ',' << job.train_scenario << ',' << job.seed << ','
                  << space_separated(job.overrides) << ',' << space_separated(job.train_overrides) << '\n';
  list.commit();
  // What the report names the sweep by, and the settings every job shares.
  OutputFile about((fs::path(plan.out_dir) / "sweep.toml").string());
  toml::array overrides;
  for (const auto& o : sweep.train_overrides) overrides.push_back(o);
  about.stream() << "# Written by `recoil sweep`; `recoil report` reads it.\n"
                 << toml::table{{"name", sweep.name}, {"file", file}, {"train_overrides", std::move(overrides)}} << "\n";
  about.commit();
  write_provenance(plan.out_dir, {});  // the build and the command line; each job's folders have their own
  return plan;
}

void select_jobs(SweepPlan& plan, const std::string& shard_text) {
  plan.share = plan.all;
  if (!shard_text.empty()) {
    const auto [index, count] = parse_shard(shard_text);
    plan.share = shard(plan.all, index, count);
  }
  plan.todo.clear();
  for (const auto& job : plan.share)
    if (!job_done(plan.out_dir, job)) plan.todo.push_back(job);
}

std::string write_slurm_script(const SweepPlan& plan, const std::string& recoil) {
  const fs::path script = fs::path(plan.out_dir) / "sweep.sbatch";
  std::ofstream s(script);
  s << "#!/bin/bash\n# " << plan.all.size() << " jobs of sweep '" << plan.sweep.name << "' from " << plan.file
    << "; one array task per job.\n#SBATCH --job-name=recoil-" << plan.sweep.name << "\n#SBATCH --array=0-"
    << plan.all.size() - 1 << "\n#SBATCH --cpus-per-task=" << std::max(1u, plan.sweep.threads_per_job)
    << "\n#SBATCH --output=" << fs::absolute(plan.out_dir).string() << "/slurm-%a.out\n"
    << "exec " << shell_quote(recoil) << " sweep " << shell_quote(fs::absolute(plan.file).string()) << " --out "
    << shell_quote(fs::absolute(plan.out_dir).string()) << " --shard \"$SLURM_ARRAY_TASK_ID/" << plan.all.size()
    << "\"\n";
  return script.string();
}

std::vector<std::string> pending_job_commands(const SweepPlan& plan, const std::string& recoil) {
  std::vector<std::string> lines;
  for (const auto& job : plan.todo) {
    const fs::path job_dir = fs::path(plan.out_dir) / job.id;
    lines.push_back(job_command_line(job_steps(plan.sweep, job, job_dir.string(), recoil), (job_dir / "log.txt").string()));
  }
  return lines;
}

std::string job_progress_line(const SweepPlan& plan, const JobProgress& p) {
  const bool see_log = p.result.outcome == JobOutcome::failed || p.result.outcome == JobOutcome::diverged;
  char head[512];
  std::snprintf(head, sizeof head, "sweep: %s %s (%zu/%zu, %.0f s, ETA %.0f s)", p.job->id.c_str(),
                outcome_text(p.result.outcome), p.finished, p.total, p.elapsed_s,
                p.elapsed_s / p.finished * (p.total - p.finished));
  return head + (p.result.detail.empty() ? "" : ": " + p.result.detail) +
         (see_log ? " see " + (fs::path(plan.out_dir) / p.job->id / "log.txt").string() : "");
}

SweepTally run_sweep_jobs(const SweepPlan& plan, const std::string& recoil,
                          const std::function<void(const JobProgress&)>& on_job) {
  // Ctrl-C / SIGTERM: the running jobs checkpoint and stop, no new job starts.
  forward_stop_signals_to_children(
      "\nrecoil sweep: stopping: the running jobs checkpoint and stop (Ctrl-C again stops them at once); "
      "run the same command again to resume\n");
  const std::vector<SweepJob>& todo = plan.todo;
  std::atomic<size_t> next{0}, finished{0};
  SweepTally tally;
  std::mutex report;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (size_t i = next++; i < todo.size() && !stop_requested(); i = next++) {
      const SweepJob& job = todo[i];
      JobResult result;
      try {
        result = run_sweep_job(plan.sweep, job, plan.out_dir, recoil);
      } catch (const std::exception& e) {
        result = {JobOutcome::failed, e.what()};
      }
      const size_t done = ++finished;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::lock_guard lock(report);
      ++tally.outcomes[result.outcome];
      if (on_job) on_job({&job, result, done, todo.size(), elapsed});
    }
  };
  std::vector<std::thread> workers;
  for (unsigned p = 0; p < std::min<size_t>(plan.parallel, std::max<size_t>(1, todo.size())); ++p)
    workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  return tally;
}

SweepEnd sweep_end(const SweepPlan& plan, const SweepTally& tally) {
  SweepEnd end;
  const size_t todo = plan.todo.size();
  if (stop_requested() || tally.count(JobOutcome::interrupted) > 0) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "recoil sweep: interrupted: %zu of %zu jobs done, %zu stopped with their checkpoints; run the same "
                  "command again to resume",
                  tally.count(JobOutcome::done) + tally.count(JobOutcome::diverged), todo,
                  tally.count(JobOutcome::interrupted));
    end.interrupted = line;
    end.exit_code = kExitInterrupted;
    return end;
  }
  if (tally.count(JobOutcome::failed) > 0)
    end.errors.push_back(std::to_string(tally.count(JobOutcome::failed)) + " of " + std::to_string(todo) +
                         " jobs failed; run the same command again to retry them");
  if (tally.count(JobOutcome::busy) > 0)
    end.errors.push_back(std::to_string(tally.count(JobOutcome::busy)) +
                         " jobs are being run by another process (their folders are locked); not run here");
  end.exit_code = end.errors.empty() ? 0 : 1;
  return end;
}

}  // namespace recoil::pipeline
