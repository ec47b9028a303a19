// An evaluation from start to end: every policy of an EvalConfig flies the
// same episodes of one scenario, and the results are written into a folder
// (metrics.csv, episodes.csv, timeseries.csv, report.md, the scenario each
// policy flew, the figures, replay.html, provenance). `recoil eval` and
// `recoil run` are this with their arguments.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "recoil/core/scenario.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/evaluation.hpp"

namespace recoil::pipeline {

// A scenario file read once per command, with its `--set` overrides; every
// policy's scenario is resolved from the same text.
class ScenarioSource {
 public:
  // Reads and checks the file (ScenarioError, as load_scenario).
  ScenarioSource(std::string file, std::vector<std::string> overrides);
  // The same with typed patches applied after the overrides (a "world"
  // patch, applied first whatever its place: another scenario's world,
  // world_patch; a robustness condition's settings).
  ScenarioSource(std::string file, std::vector<std::string> overrides, std::vector<ScenarioPatch> patches);
  const Scenario& shared() const { return shared_; }
  const std::string& file() const { return file_; }
  const std::vector<std::string>& overrides() const { return override_text_; }
  // The same file, not read again, with other overrides (ScenarioError, as the constructor).
  ScenarioSource with_overrides(std::vector<std::string> overrides) const;
  // The same file, not read again, with these overrides and patches.
  ScenarioSource with_patches(std::vector<std::string> overrides, std::vector<ScenarioPatch> patches) const;
  // The typed patches given (not the overrides).
  std::vector<ScenarioPatch> given_patches() const;
  // What `policy` flies: the shared scenario with the policy slot and the
  // policy's own settings applied, one environment per episode.
  Scenario for_policy(const PolicyChoice& policy, uint32_t episodes) const;

 private:
  ScenarioSource(std::string file, std::string text, std::vector<std::string> overrides,
                 std::vector<ScenarioPatch> patches);
  std::string file_, text_;
  std::vector<std::string> override_text_;
  std::vector<ScenarioPatch> patches_;  // the overrides, each parsed once here, then the patches given
  Scenario shared_;
};

// What only the learning library (libtorch) can read from a policy.pt: its
// record (policy_world.hpp), read once per file and evaluation. Empty in
// builds without it: then a policy file flies the scenario's settings as they are.
struct PolicyFileFacts {
  PolicyRecordReader read_record;
};

struct EvalRequest {
  EvalConfig config;
  std::string out_dir;
  bool figures = true;  // the figures and replay.html
  bool mcap = false;    // episodes.mcap
  bool ulog = false;    // ulog/<policy>_episode<N>.ulg, PX4 flight logs (docs/ulog.md)
  double ulog_accelerometer_noise_m_s2 = 0;  // σ of the logged accelerometer's white noise
  std::string command;     // the command line report.md names
  std::string invoked_as;  // the one the replay page names; "" = command
  PolicyFileFacts facts;
  std::function<void(const std::string&)> progress;  // one line per policy flown
  std::function<void(const std::string&)> warning;   // a problem that does not stop the evaluation
};

struct EvalOutcome {
  std::string table;                  // the markdown table of report.md
  std::string replay_note;            // why the replay is shortened or absent; ""
  std::vector<std::string> diverged;  // one line per diverged episode (exit 3)
  std::string robustness_table;       // "" without a robustness suite
};

// Checks the inputs before any work (names, train logs, free space, replay
// assets), flies every policy and writes the folder. Throws on bad input
// with nothing written that looks complete.
EvalOutcome run_evaluation(const ScenarioSource& scenario, const EvalRequest& request);

// `recoil eval FILE --set ... --policy NAME=... --policy-set NAME:... --episodes N`
// for an EvalConfig (as `recoil run` names what it evaluated).
std::string eval_command_line(const ScenarioSource& scenario, const EvalConfig& config);

// runs/<prefix>-YYYYmmdd-HHMMSS, local time.
std::string default_run_folder(const std::string& prefix);

}  // namespace recoil::pipeline
