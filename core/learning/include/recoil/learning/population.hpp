// A population of trainings inside one `recoil train`: train.population
// members of the same recipe, each from random weights with its own seed,
// and policy.pt the member whose best quality check ranks first (the order
// of best_quality_policy.hpp: fewest lost, then on aim, then the metric).
// PPO from scratch is a seed lottery (docs/results/field.md: the same recipe
// gives p_x 0.08-0.13 m on five seeds); the population draws several tickets
// and keeps the best one, judged on the check episodes alone (train.quality_seed),
// never on an evaluation's. With train.population_selection_episodes the
// members rank instead on their best checks flown again on other episodes
// (train.population_selection_seed): a best check is the best of many on the
// same 32 episodes, and flatters its member.
//
// Each member is a child `recoil train` (so it is the very training that
// `recoil train FILE --seed S` gives, bit for bit), train.population_parallel
// at a time. Files in OUT:
//   member_K/          member K's training folder (its train.log: what it printed)
//   population.csv     one row per member: seed, outcome, its best check, that
//                      check flown again (again_*), wall time
//   policy.pt, train_log.csv, summary.md, scenario.toml, policy_quality_best.toml,
//   training.png       copies of the chosen member's (policy.pt last)
// No libtorch here: members are processes, their results files.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "recoil/learning/best_quality_policy.hpp"

namespace recoil::learning {

// Member K's (1-based) training seed: the command's seed for member 1, so that
// member 1 is the training without a population; seed + 1000 (K - 1) after.
uint64_t population_member_seed(uint64_t seed, uint32_t member);

struct PopulationRequest {
  std::string recoil;                  // the recoil executable the members run
  std::string scenario_file;           // as given to `recoil train`
  std::vector<std::string> overrides;  // the command's --set and --world, in order
  std::string out_dir;
  uint64_t seed = 1;                   // the command's seed (after --seed)
  uint32_t members = 2;                // train.population
  uint32_t parallel = 1;               // at most this many members at once
  QualityMetric metric = QualityMetric::p_x;  // train.quality_metric: ranks members as it ranks checks
  bool resume = false;                 // members with a checkpoint resume, finished ones are kept;
                                       // without it, a folder with a checkpoint is refused
  uint32_t epochs = 0;                 // train.epochs, for the progress lines
  // train.population_selection_episodes > 0: scores a finished member's
  // policy.pt (population_selection_flights, quality_checks.hpp); the members
  // rank on these scores. Empty: on their best checks.
  std::function<QualityScore(const std::string& policy_file, uint32_t epoch)> fly_again;
  std::string fly_again_label;         // what fly_again flies, for the progress line ("128 episodes of seed 5151")
};

enum class MemberOutcome { trained, kept, failed, interrupted, not_started };

struct PopulationMember {
  uint32_t member = 0;  // 1-based
  uint64_t seed = 0;
  std::string out_dir;
  MemberOutcome outcome = MemberOutcome::failed;
  std::string failure;                 // why, when failed
  std::optional<QualityScore> best;    // its best check (policy_quality_best.toml)
  std::optional<QualityScore> again;   // that check's policy flown again (PopulationRequest::fly_again)
  double wall_s = 0;                   // this command's time on it (0: kept from before)
};

struct PopulationResult {
  std::vector<PopulationMember> members;  // in member order
  std::optional<uint32_t> chosen;         // 1-based; none when no member finished with a check
  bool interrupted = false;               // a stop request ended it; run again with --resume
  double wall_s = 0;
};

// The member that ranks first among those that trained or were kept (on a
// tie the lower member number), on its score flown again when the population
// flew its members again, else on its best check; nullopt when none has one.
std::optional<uint32_t> choose_population_member(const std::vector<PopulationMember>& members, QualityMetric metric);

// Runs the members (SIGINT/SIGTERM reach them as SIGHUP: they checkpoint and stop),
// writes OUT/population.csv and, once every member is done, the chosen
// member's files into OUT. `progress` gets a line now and then (member
// started, member done, the running members' epochs every ~30 s).
// Throws TrainError when OUT cannot be written or no member could be chosen.
PopulationResult train_population(const PopulationRequest& request,
                                  const std::function<void(const std::string&)>& progress);

// For people, at the end: one line per member and which was chosen.
std::string describe_population(const PopulationResult& result, const std::string& out_dir);

}  // namespace recoil::learning
