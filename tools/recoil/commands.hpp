// The subcommands of the `recoil` tool. Each returns the process exit code:
// 0 success, 1 bad input (scenario, plugin), 3 a simulation diverged,
// 4 interrupted (SIGINT/SIGTERM) with the work left resumable (kExitInterrupted).
#pragma once

#include <string>
#include <vector>

namespace recoil::cli {

struct ScenarioArgs {
  std::string file;
  std::vector<std::string> overrides;  // --set key=value
};

int validate(const ScenarioArgs& args);
int list_plugins(const std::vector<std::string>& extra_dirs);
int rollout(const ScenarioArgs& args, const std::string& out_dir, bool mcap);
// `recoil replay DIR`: replay.html (and episodes.mcap) from a finished run folder.
int replay(const std::string& run_dir, const std::string& out_file, bool mcap);

struct BenchArgs {
  ScenarioArgs scenario;  // file may be empty: the built-in defaults
  unsigned envs = 1024;
  unsigned steps = 2000;
  unsigned threads = 0;
};
int bench(const BenchArgs& args);

struct TrainArgs {
  ScenarioArgs scenario;
  std::string out_dir;
  std::vector<uint64_t> seed;  // at most one: --seed N overrides [scenario] seed
  bool resume = false;
};
int train(const TrainArgs& args);  // only in builds with RECOIL_WITH_TORCH

struct ExportArgs {
  std::string policy_file;
  std::string out_dir;
  std::vector<std::string> formats;  // "c", "onnx"; none: both
  std::string plugin_name;           // empty: from the policy file's name
};
int export_policy(const ExportArgs& args);  // only in builds with RECOIL_WITH_TORCH

struct EvalArgs {
  ScenarioArgs scenario;
  std::vector<std::string> policies;    // NAME=path/policy.pt | NAME=plugin:<name> | NAME=path.so
  std::vector<std::string> train_logs;  // NAME=path/train_log.csv, for the training-curve figure
  std::vector<std::string> policy_sets; // NAME:key=value, an override of that policy's scenario only
  unsigned episodes = 8;
  std::string out_dir;                  // empty: runs/eval-<time>
  bool no_plots = false;                // no figures and no replay.html
  bool mcap = false;                    // episodes.mcap
  std::string suite;                    // "" or a robustness suite file
};
int eval(const EvalArgs& args);

// The main job: evaluate the policies of the scenario's [eval] section.
int run(const ScenarioArgs& args, const std::string& out_dir, bool mcap);

struct SweepArgs {
  std::string file;
  std::string out_dir;   // empty: runs/<sweep name>
  std::string shard;     // "I/N"
  unsigned parallel = 0; // 0: the sweep file's value
  bool emit_slurm = false;
  bool dry_run = false;
};
int sweep(const SweepArgs& args);
// require_complete: exit 1 unless every job of DIR/jobs.csv is finished and readable.
// out_dir "": the tables and figure go into the sweep folder.
int report(const std::string& sweep_dir, const std::string& out_dir = "", bool require_complete = false);

struct TuneArgs {
  ScenarioArgs scenario;
  std::string plugin;                   // the policy plugin whose keys are tuned
  std::vector<std::string> parameters;  // key=initial,step,min,max
  std::vector<std::string> fixed;       // key=value, held fixed
  std::string objective = "p_x";
  unsigned episodes = 64;
  int evaluations = 60;
  double max_aim_error_deg = 0;         // 0: no aim constraint
  std::string aim_constraint = "elevation";  // what it bounds: "elevation" (|elevation| of body x) or "error"
  std::string log;                      // the search's log (CSV)
};
int tune(const TuneArgs& args);

// Prints a one-line error per problem to stderr, "recoil <command>: ..." style.
void print_error(const std::string& command, const std::string& message);
// "recoil <command>: warning: ..." for each of a scenario's warnings.
void print_warnings(const std::string& command, const std::vector<std::string>& warnings);

}  // namespace recoil::cli
