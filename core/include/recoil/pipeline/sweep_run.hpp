// Running a sweep (pipeline/sweep.hpp): the sweep folder's listing
// (jobs.csv, sweep.toml, provenance), the share of jobs still to run, a job
// array script for Slurm, and the local runner: `parallel` jobs at a time as
// child processes, stopping cleanly on SIGINT/SIGTERM.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "recoil/pipeline/sweep.hpp"

namespace recoil::pipeline {

struct SweepRunOptions {
  std::string out_dir;    // "": runs/<sweep name>
  unsigned parallel = 0;  // 0: the sweep file's value
  std::string shard;      // "I/N" or "" (every job): checked before anything is written
  // Reads [train] as `recoil train` does (validate's TrainSectionCheck); empty: not checked.
  std::function<void(const Scenario&)> check_train;
};

struct SweepPlan {
  SweepConfig sweep;
  std::string file;     // the sweep file, as given
  std::string out_dir;
  std::vector<SweepJob> all, share, todo;  // every job; this shard's; this shard's not done
  unsigned parallel = 1;
};

// Reads the sweep file, checks every job's scenarios (check_sweep_jobs), and only then writes
// DIR/jobs.csv, DIR/sweep.toml and the provenance; every job in the share, none selected to run yet.
// A bad --shard or --out throws before anything is written.
SweepPlan plan_sweep(const std::string& file, const SweepRunOptions& options);
// This shard's jobs ("I/N", "" for all) and those of them not done yet.
void select_jobs(SweepPlan& plan, const std::string& shard);
// DIR/sweep.sbatch: one array task per job, task i runs shard i/N. Returns its path.
std::string write_slurm_script(const SweepPlan& plan, const std::string& recoil);
// The shell command of every job still to run (--dry-run).
std::vector<std::string> pending_job_commands(const SweepPlan& plan, const std::string& recoil);

struct JobProgress {
  const SweepJob* job;
  JobResult result;
  size_t finished, total;
  double elapsed_s;
};
// "sweep: <id> done (3/8, 12 s, ETA 20 s)[: detail][ see <log>]"
std::string job_progress_line(const SweepPlan& plan, const JobProgress& progress);

struct SweepTally {
  std::map<JobOutcome, size_t> outcomes;
  size_t count(JobOutcome outcome) const {
    const auto it = outcomes.find(outcome);
    return it == outcomes.end() ? 0 : it->second;
  }
};
// Runs plan.todo, `plan.parallel` at a time; on_job is called (one at a
// time) as each job ends. Installs the stop-signal forwarding first.
SweepTally run_sweep_jobs(const SweepPlan& plan, const std::string& recoil,
                          const std::function<void(const JobProgress&)>& on_job);

struct SweepEnd {
  int exit_code = 0;                  // 0, 1 (failed or busy jobs) or kExitInterrupted
  std::vector<std::string> errors;    // for "recoil sweep: error: ..."
  std::string interrupted;            // the line printed when stopped, else ""
};
SweepEnd sweep_end(const SweepPlan& plan, const SweepTally& tally);

}  // namespace recoil::pipeline
