// A sweep: a grid of training runs (policy kind × seed, or H × T_t × seed),
// each trained and then evaluated under the paper's protocol, as independent
// jobs that can run as local processes or as a cluster job array.
//
//   [sweep]
//   name = "table3"
//   train_scenario = "../train_it_policy.toml"  # unless an axis has key = "scenario"
//   eval_scenario = "../paper.toml"
//   episodes = 8
//   parallel = 2            # local processes at once
//   threads_per_job = 1
//   train_overrides = ["train.epochs=300"]  # --set for every job's training only
//   [[sweep.axis]]
//   key = "shot.lead_time_s"              # any scenario key, "scenario" or "seed"
//   values = [0.1, 0.5, 1.0, 2.0]
//   labels = ["0.1", "0.5", "1.0", "2.0"] # optional, for tables and folder names
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace recoil {
struct Scenario;
}

namespace recoil::pipeline {

struct SweepAxis {
  std::string key;
  std::vector<std::string> values;  // TOML text of each value ("0.5", "\"a.toml\"")
  std::vector<std::string> labels;  // shown in tables and folder names
  bool labels_given = false;        // else folder names say key=value
};

struct SweepJob {
  uint32_t index = 0;
  std::string id;                                   // "IT-Policy_seed3", "H10_Tt0.5_seed2": its folder name
  std::vector<std::pair<std::string, std::string>> labels;  // axis key → label
  std::string train_scenario;                       // absolute path
  uint64_t seed = 1;
  std::vector<std::string> overrides;               // --set key=value for train and eval
  std::vector<std::string> train_overrides;         // --set key=value for the training only
};

// The most jobs a sweep may expand to (the product of its axes' value counts).
inline constexpr uint64_t kMaxSweepJobs = 100000;

struct SweepConfig {
  std::string file, base_dir, name;
  std::string train_scenario, eval_scenario;  // absolute
  uint32_t episodes = 8, parallel = 2, threads_per_job = 1;
  std::vector<std::string> train_overrides;  // every job's training, before the axes' overrides
  std::vector<SweepAxis> axes;
};

// Reads a sweep file; errors name file, line and key (ScenarioError), and
// two jobs of one name (folder) are refused.
SweepConfig load_sweep(const std::string& file);
// The same from the file's text; `file` names it in messages and anchors relative paths.
SweepConfig parse_sweep(const std::string& text, const std::string& file);
// Every scenario the jobs read (each job's training scenario with its
// settings, then `check_train` on it when given, and the evaluation scenario
// with its settings), as the jobs will read them: before anything is listed,
// emitted or run. Throws ScenarioError naming the job of each problem.
void check_sweep_jobs(const SweepConfig& sweep, const std::function<void(const Scenario&)>& check_train);
// Every combination of the axes' values, the first axis varying slowest.
std::vector<SweepJob> expand_sweep(const SweepConfig& sweep);
// The jobs of shard `index` of `count` (job.index % count == index).
std::vector<SweepJob> shard(const std::vector<SweepJob>& jobs, uint32_t index, uint32_t count);
// "I/N" → (I, N); throws std::invalid_argument on anything else.
std::pair<uint32_t, uint32_t> parse_shard(const std::string& text);

// A job is done when its folder holds DONE (written last, after its evaluation).
bool job_done(const std::string& sweep_dir, const SweepJob& job);

// The commands of a job, in order: `recoil train` (with --resume when its
// folder holds a checkpoint), then `recoil eval` of the trained policy.
struct JobStep {
  std::string name;               // "train", "eval"
  std::vector<std::string> argv;  // argv[0]: the recoil binary
};
std::vector<JobStep> job_steps(const SweepConfig& sweep, const SweepJob& job, const std::string& job_dir,
                               const std::string& recoil);
// The steps as one shell command line (for --dry-run and the job's log).
std::string job_command_line(const std::vector<JobStep>& steps, const std::string& log);

enum class JobOutcome {
  done,         // trained and evaluated: DONE written
  diverged,     // done, but some evaluation episodes diverged (eval exit 3)
  failed,       // a step failed: see the job's log.txt
  interrupted,  // stopped by SIGINT/SIGTERM; resumable, not failed
  busy,         // another process holds the job folder's lock
};
struct JobResult {
  JobOutcome outcome = JobOutcome::failed;
  std::string detail;  // which step, its exit code; the lock holder's pid
};

// Runs one job in DIR/<job id>: takes the folder's lock, writes job.toml,
// runs the steps as child processes (output appended to log.txt) and writes
// DONE last. Call forward_stop_signals_to_children() first.
JobResult run_sweep_job(const SweepConfig& sweep, const SweepJob& job, const std::string& sweep_dir,
                        const std::string& recoil);

}  // namespace recoil::pipeline
