#include "recoil/learning/population.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "recoil/core/output_file.hpp"
#include "recoil/learning/train_log.hpp"
#include "recoil/learning/trainer.hpp"
#include "recoil/pipeline/child_process.hpp"

namespace fs = std::filesystem;

namespace recoil::learning {

namespace {

using Clock = std::chrono::steady_clock;

// A finished training leaves policy.pt (only once every epoch is done).
bool member_finished(const std::string& dir) { return fs::is_regular_file(fs::path(dir) / "policy.pt"); }

// Epochs in a member's train_log.csv so far (its rows after the header).
uint32_t member_epochs(const std::string& dir) {
  std::ifstream log(fs::path(dir) / "train_log.csv");
  uint32_t lines = 0;
  for (std::string line; std::getline(log, line);) lines += !line.empty();
  return lines > 0 ? lines - 1 : 0;
}

std::vector<std::string> member_argv(const PopulationRequest& r, const PopulationMember& m) {
  std::vector<std::string> argv{r.recoil, "train", r.scenario_file, "--out", m.out_dir, "--seed", std::to_string(m.seed)};
  for (const auto& o : r.overrides) argv.insert(argv.end(), {"--set", o});
  // Last, so it wins: a member is one training, not a population of its own.
  argv.insert(argv.end(), {"--set", "train.population=1"});
  if (r.resume && fs::is_regular_file(fs::path(m.out_dir) / "checkpoint.pt")) argv.push_back("--resume");
  return argv;
}

const char* outcome_name(MemberOutcome o) {
  switch (o) {
    case MemberOutcome::trained: return "trained";
    case MemberOutcome::kept: return "kept";
    case MemberOutcome::failed: return "failed";
    case MemberOutcome::interrupted: return "interrupted";
    case MemberOutcome::not_started: return "not started";
  }
  return "?";
}

std::string describe_check(const QualityScore& s) {
  return "best check epoch " + std::to_string(s.epoch) + ": " + describe_quality_score(s);
}

void write_population_csv(const PopulationResult& result, const std::string& out_dir) {
  OutputFile csv((fs::path(out_dir) / "population.csv").string());
  auto& s = csv.stream();
  // Numbers as the training log writes them.
  s << "member,seed,outcome,best_epoch,lost,aim_error_deg,off_aim,p_x_m,p_norm_m,worst_aim_error_deg,target_ratio,"
       "again_lost,again_aim_error_deg,again_off_aim,again_p_x_m,again_p_norm_m,again_worst_aim_error_deg,"
       "again_target_ratio,wall_s,chosen\n";
  auto score = [&s](const std::optional<QualityScore>& q, bool with_epoch) {
    if (!q) {
      s << (with_epoch ? ",,,,,,,," : ",,,,,,,");
      return;
    }
    if (with_epoch) s << q->epoch << ',';
    s << q->lost << ',' << train_log_number(q->aim_error_deg) << ',' << (q->off_aim ? 1 : 0) << ','
      << train_log_number(q->p_x_m) << ',' << train_log_number(q->p_norm_m) << ','
      << train_log_number(q->worst_aim_error_deg) << ',' << train_log_number(q->target_ratio) << ',';
  };
  for (const auto& m : result.members) {
    s << m.member << ',' << m.seed << ',' << outcome_name(m.outcome) << ',';
    score(m.best, true);
    score(m.again, false);
    s << train_log_number(m.wall_s) << ',' << (result.chosen == m.member ? 1 : 0) << '\n';
  }
  csv.commit();
}

// The chosen member's results become the population's: what `recoil eval`
// and the summary read from a training folder.
void copy_chosen_member(const PopulationMember& m, const std::string& out_dir) {
  // policy.pt last: while it is absent the folder holds no result, so a copy
  // stopped half-way never pairs it with another member's log.
  for (const char* name : {"train_log.csv", "summary.md", "scenario.toml", "policy_quality_best.toml", "training.png",
                           "policy.pt"}) {
    const fs::path from = fs::path(m.out_dir) / name;
    const fs::path to = fs::path(out_dir) / name;
    std::error_code error;
    if (!fs::is_regular_file(from)) {
      fs::remove(to, error);  // an earlier choice's, which this member does not have
      continue;
    }
    const fs::path partial = to.string() + ".partial";
    fs::copy_file(from, partial, fs::copy_options::overwrite_existing, error);
    if (!error) fs::rename(partial, to, error);
    if (error) {
      std::error_code ignored;
      fs::remove(partial, ignored);
      throw TrainError("population: cannot copy " + from.string() + " to " + to.string() + ": " + error.message());
    }
  }
}

// A member that trained or was kept, with its best check: one that can be flown again and chosen.
bool finished_with_check(const PopulationMember& m) {
  return m.best && (m.outcome == MemberOutcome::trained || m.outcome == MemberOutcome::kept);
}

// The final ranking's flights (PopulationRequest::fly_again), one member after
// the other on the cores the members had; a member whose flights fail is failed.
void fly_members_again(const PopulationRequest& request, PopulationResult& result,
                       const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  say("population: flying each member's best check again on " + request.fly_again_label + " to rank them");
  for (PopulationMember& m : result.members) {
    if (!finished_with_check(m)) continue;
    const std::string label = "member " + std::to_string(m.member) + "/" + std::to_string(request.members);
    try {
      const auto start = Clock::now();
      m.again = request.fly_again((fs::path(m.out_dir) / "policy.pt").string(), m.best->epoch);
      char wall[32];
      std::snprintf(wall, sizeof wall, " (%.0f s)", std::chrono::duration<double>(Clock::now() - start).count());
      say(label + " flown again" + wall + ": " + describe_quality_score(*m.again));
    } catch (const std::exception& e) {
      m.outcome = MemberOutcome::failed;
      m.failure = std::string("flying its best check again: ") + e.what();
      say(label + " failed: " + m.failure);
    }
  }
}

}  // namespace

uint64_t population_member_seed(uint64_t seed, uint32_t member) {
  return seed + 1000ull * (member > 0 ? member - 1 : 0);
}

std::optional<uint32_t> choose_population_member(const std::vector<PopulationMember>& members, QualityMetric metric) {
  // Flown again: every member ranks on those flights (one without is not comparable).
  const bool flown_again =
      std::any_of(members.begin(), members.end(), [](const auto& m) { return finished_with_check(m) && m.again; });
  std::optional<uint32_t> chosen;
  const QualityScore* best = nullptr;
  for (const auto& m : members) {
    if (!finished_with_check(m) || (flown_again && !m.again)) continue;
    const QualityScore& score = flown_again ? *m.again : *m.best;
    if (!best || better_quality(score, *best, metric)) {
      best = &score;
      chosen = m.member;
    }
  }
  return chosen;
}

PopulationResult train_population(const PopulationRequest& request,
                                  const std::function<void(const std::string&)>& progress) {
  PopulationResult result;
  for (uint32_t k = 1; k <= request.members; ++k) {
    PopulationMember m;
    m.member = k;
    m.seed = population_member_seed(request.seed, k);
    m.out_dir = (fs::path(request.out_dir) / ("member_" + std::to_string(k))).string();
    result.members.push_back(m);
  }
  // As a single training refuses a folder with a checkpoint unless resumed,
  // before anything is touched.
  if (!request.resume) {
    std::vector<std::string> earlier;
    for (const auto& m : result.members)
      if (fs::exists(fs::path(m.out_dir) / "checkpoint.pt")) earlier.push_back(m.out_dir + "/checkpoint.pt");
    if (fs::exists(fs::path(request.out_dir) / "population.csv")) earlier.push_back(request.out_dir + "/population.csv");
    if (fs::exists(fs::path(request.out_dir) / "checkpoint.pt")) earlier.push_back(request.out_dir + "/checkpoint.pt");
    if (!earlier.empty())
      throw TrainError(earlier.front() + " exists: pass --resume to continue that population, or choose another --out");
  }
  std::error_code error;
  fs::create_directories(request.out_dir, error);
  if (error) throw TrainError("population: cannot create " + request.out_dir + ": " + error.message());
  // Until a choice is made, the folder holds no result: an earlier choice is
  // no longer this population's once anything is trained again.
  fs::remove(fs::path(request.out_dir) / "policy.pt", error);

  forward_stop_signals_to_children(
      "\nrecoil train: stopping the population: every running member checkpoints and stops (Ctrl-C again stops them "
      "at once); continue with --resume\n");
  const auto start = Clock::now();
  std::mutex lock;
  std::condition_variable all_done;
  std::atomic<uint32_t> next{0};
  enum class State { waiting, running, ended };
  std::vector<State> state(result.members.size(), State::waiting);  // guarded by lock
  bool finished = false;                                            // guarded by lock
  auto set_state = [&](size_t i, State s) {
    std::lock_guard guard(lock);
    state[i] = s;
  };
  auto say = [&](const std::string& line) {
    std::lock_guard guard(lock);
    if (progress) progress(line);
  };

  auto worker = [&] {
    for (uint32_t i = next++; i < result.members.size() && !stop_requested(); i = next++) {
      PopulationMember& m = result.members[i];
      const std::string label = "member " + std::to_string(m.member) + "/" + std::to_string(request.members) +
                                " (seed " + std::to_string(m.seed) + ")";
      try {
        // Done before: a policy.pt and every epoch asked for now (more epochs
        // resume it, as a single training's --resume does).
        if (request.resume && member_finished(m.out_dir) && member_epochs(m.out_dir) >= request.epochs) {
          m.outcome = MemberOutcome::kept;
        } else {
          fs::create_directories(m.out_dir);
          say(label + " started; its output: " + m.out_dir + "/train.log");
          const auto member_start = Clock::now();
          set_state(i, State::running);
          const ChildResult r = run_child(member_argv(request, m), (fs::path(m.out_dir) / "train.log").string());
          m.wall_s = std::chrono::duration<double>(Clock::now() - member_start).count();
          const bool stopped = r.stopped_on_request();
          if (stopped) {
            m.outcome = MemberOutcome::interrupted;
          } else if (!r.ok() || !member_finished(m.out_dir)) {
            m.outcome = MemberOutcome::failed;
            m.failure = r.ok() ? "no policy.pt" : r.describe();
          } else {
            m.outcome = MemberOutcome::trained;
          }
        }
        if (m.outcome == MemberOutcome::trained || m.outcome == MemberOutcome::kept) {
          m.best = read_best_quality_record(m.out_dir);
          if (!m.best) {
            m.outcome = MemberOutcome::failed;
            m.failure = "no quality check recorded (policy_quality_best.toml)";
          }
        }
      } catch (const std::exception& e) {
        m.outcome = MemberOutcome::failed;
        m.failure = e.what();
      }
      set_state(i, State::ended);
      char wall[64];
      std::snprintf(wall, sizeof wall, " in %.0f s", m.wall_s);
      switch (m.outcome) {
        case MemberOutcome::trained: say(label + " done" + wall + ": " + describe_check(*m.best)); break;
        case MemberOutcome::kept: say(label + " already done: " + describe_check(*m.best)); break;
        case MemberOutcome::failed: say(label + " failed: " + m.failure + " (see " + m.out_dir + "/train.log)"); break;
        case MemberOutcome::interrupted: say(label + " stopped with its checkpoint"); break;
        case MemberOutcome::not_started: break;
      }
    }
  };

  // Every ~30 s, where the running members are: a population is long work.
  std::thread monitor([&] {
    std::unique_lock guard(lock);
    while (!all_done.wait_for(guard, std::chrono::seconds(30), [&] { return finished; })) {
      std::string line = "population: ";
      bool any = false;
      for (size_t i = 0; i < result.members.size(); ++i) {
        if (state[i] != State::running) continue;
        const PopulationMember& m = result.members[i];  // its member, seed and folder only: the worker writes the rest
        const uint32_t epochs = member_epochs(m.out_dir);
        line += (any ? ", member " : "member ") + std::to_string(m.member) + " epoch " + std::to_string(epochs) + "/" +
                std::to_string(request.epochs);
        any = true;
      }
      if (any && progress) progress(line);
    }
  });

  std::vector<std::thread> workers;
  for (uint32_t p = 0; p < std::max(1u, std::min(request.parallel, request.members)); ++p) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  {
    std::lock_guard guard(lock);
    finished = true;
  }
  all_done.notify_all();
  monitor.join();

  result.interrupted = stop_requested();
  for (size_t i = 0; i < result.members.size(); ++i) {
    if (state[i] == State::waiting) result.members[i].outcome = MemberOutcome::not_started;  // stopped before its turn
    if (result.members[i].outcome == MemberOutcome::interrupted) result.interrupted = true;
  }
  if (!result.interrupted && request.fly_again) fly_members_again(request, result, progress);
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();  // the flights too
  if (!result.interrupted) {
    result.chosen = choose_population_member(result.members, request.metric);
    if (!result.chosen) {
      write_population_csv(result, request.out_dir);
      throw TrainError("population: no member finished with a quality check; see " + request.out_dir +
                       "/population.csv and each member's train.log");
    }
    copy_chosen_member(result.members[*result.chosen - 1], request.out_dir);
  }
  write_population_csv(result, request.out_dir);
  return result;
}

std::string describe_population(const PopulationResult& result, const std::string& out_dir) {
  std::string text = "recoil train: population of " + std::to_string(result.members.size()) + " in " +
                     std::to_string(static_cast<long>(std::lround(result.wall_s))) + " s (" + out_dir +
                     "/population.csv):\n";
  for (const auto& m : result.members) {
    text += "  member " + std::to_string(m.member) + " (seed " + std::to_string(m.seed) + "): ";
    if (finished_with_check(m)) {
      text += describe_check(*m.best);
      if (m.again) text += "\n    flown again: " + describe_quality_score(*m.again);
    } else {
      text += std::string(outcome_name(m.outcome)) + (m.failure.empty() ? "" : ": " + m.failure);
    }
    text += result.chosen == m.member ? "  <- chosen\n" : "\n";
  }
  if (result.chosen)
    text += "  " + out_dir + "/policy.pt is member " + std::to_string(*result.chosen) + "'s (its folder: " +
            result.members[*result.chosen - 1].out_dir + ")";
  return text;
}

}  // namespace recoil::learning
