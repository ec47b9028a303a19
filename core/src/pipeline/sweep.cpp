#include "recoil/pipeline/sweep.hpp"

#include <algorithm>
#include <csignal>
#include <map>
#include <filesystem>
#include <optional>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"
#include "recoil/pipeline/child_process.hpp"

namespace recoil::pipeline {

namespace fs = std::filesystem;

namespace {

std::string value_text(const toml::node& node) {
  std::ostringstream out;
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* i = node.as_integer()) out << i->get();
  else if (const auto* f = node.as_floating_point()) out << f->get();
  else if (const auto* b = node.as_boolean()) out << (b->get() ? "true" : "false");
  return out.str();
}

std::string folder_safe(std::string text) {
  for (char& c : text)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_')) c = '_';
  return text;
}

}  // namespace

SweepConfig load_sweep(const std::string& file) {
  std::string text;
  try {
    text = read_input_file(file, "sweep file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError({e.what()});
  }
  return parse_sweep(text, file);
}

SweepConfig parse_sweep(const std::string& text, const std::string& file) {
  const toml::table document = parse_toml_document(text, file);
  Diagnostics diagnostics;
  toml::table resolved;
  SweepConfig sweep;
  sweep.file = file;
  sweep.base_dir = folder_of_file(file);
  TableReader root(&document, "", file, diagnostics, resolved);
  TableReader r = root.child("sweep");
  sweep.name = r.text("name", fs::path(file).stem().string());
  const std::string train = r.text("train_scenario", "");
  const std::string eval = r.text("eval_scenario", "");
  sweep.episodes = static_cast<uint32_t>(r.integer("episodes", 8, Range::between(1, 10000)));
  sweep.parallel = static_cast<uint32_t>(r.integer("parallel", 2, Range::between(1, 256)));
  sweep.threads_per_job = static_cast<uint32_t>(r.integer("threads_per_job", 1, Range::between(0, 256)));
  sweep.train_overrides = r.text_list("train_overrides");
  for (const auto& o : sweep.train_overrides)
    if (o.find('=') == std::string::npos)
      diagnostics.error(r.location("train_overrides") + ": '" + o + "' is not key=value");
  r.accept("axis");
  r.finish();
  root.finish();
  if (eval.empty()) diagnostics.error(r.location("eval_scenario") + ": required: the scenario every policy is evaluated on");
  sweep.eval_scenario = resolve_near(sweep.base_dir, eval);
  if (!train.empty()) sweep.train_scenario = resolve_near(sweep.base_dir, train);

  const toml::table* section = document["sweep"].as_table();
  const toml::array* axes = section ? section->get_as<toml::array>("axis") : nullptr;
  bool has_scenario_axis = false;
  if (!axes || axes->empty()) diagnostics.error(file + ": sweep.axis: a sweep needs at least one [[sweep.axis]]");
  for (size_t i = 0; axes && i < axes->size(); ++i) {
    toml::table axis_resolved;
    const std::string where = "sweep.axis[" + std::to_string(i) + "]";
    TableReader a((*axes)[i].as_table(), where, file, diagnostics, axis_resolved);
    SweepAxis axis;
    axis.key = a.text("key", "");
    axis.labels = a.text_list("labels");
    a.accept("values");
    a.finish();
    const toml::array* values = (*axes)[i].as_table() ? (*axes)[i].as_table()->get_as<toml::array>("values") : nullptr;
    if (axis.key.empty()) diagnostics.error(a.location("key") + ": required");
    if (!values || values->empty()) {
      diagnostics.error(a.location("values") + ": required: a non-empty array");
      continue;
    }
    for (const auto& v : *values) axis.values.push_back(value_text(v));
    if (axis.key == "scenario")
      for (auto& v : axis.values) v = resolve_near(sweep.base_dir, v);
    axis.labels_given = !axis.labels.empty();
    if (axis.labels.empty())
      for (const auto& v : axis.values) axis.labels.push_back(axis.key == "scenario" ? fs::path(v).stem().string() : v);
    if (axis.labels.size() != axis.values.size())
      diagnostics.error(a.location("labels") + ": needs one label per value");
    if (axis.key == "seed")
      for (const auto& v : *values)
        if (!v.is_integer() || v.as_integer()->get() < 0) diagnostics.error(a.location("values") + ": seeds are whole numbers >= 0");
    has_scenario_axis |= axis.key == "scenario";
    sweep.axes.push_back(std::move(axis));
  }
  if (!has_scenario_axis && sweep.train_scenario.empty())
    diagnostics.error(r.location("train_scenario") + ": required unless an axis has key = \"scenario\"");
  // The grid is the product of the axes: said before it is expanded, not when memory runs out.
  uint64_t jobs = 1;
  for (const SweepAxis& axis : sweep.axes) jobs = std::min<uint64_t>(jobs * axis.values.size(), kMaxSweepJobs + 1);
  if (jobs > kMaxSweepJobs)
    diagnostics.error(file + ": sweep.axis: more than " + std::to_string(kMaxSweepJobs) +
                      " jobs (the product of the axes' value counts)");
  diagnostics.throw_if_any();
  // Each job has a folder of its own, named by its labels: two jobs of one
  // name would share it (and the second find the first's lock).
  std::map<std::string, uint32_t> first_of;
  for (const SweepJob& job : expand_sweep(sweep)) {
    const auto [it, fresh] = first_of.emplace(job.id, job.index);
    if (!fresh)
      diagnostics.error(node_location(file, *axes) + ": sweep.axis: jobs " + std::to_string(it->second) + " and " +
                        std::to_string(job.index) + " are both named '" + job.id +
                        "' (a value given twice, or labels that read alike in a folder name); each job needs a name of its own");
  }
  diagnostics.throw_if_any();
  return sweep;
}

void check_sweep_jobs(const SweepConfig& sweep, const std::function<void(const Scenario&)>& check_train) {
  // Every scenario a job reads, with the job's settings; each problem once,
  // named with the first job it came from.
  Diagnostics diagnostics;
  std::vector<std::string> seen;
  auto check = [&](const std::string& file, const std::vector<std::string>& overrides, bool train, const SweepJob& job) {
    std::vector<std::string> messages;
    try {
      const Scenario scenario = load_scenario(file, overrides);
      if (train && check_train) check_train(scenario);
    } catch (const ScenarioError& e) {
      messages = e.messages();
    } catch (const std::exception& e) {
      messages = {e.what()};
    }
    for (const std::string& message : messages) {
      if (std::find(seen.begin(), seen.end(), message) != seen.end()) continue;
      seen.push_back(message);
      diagnostics.error(message + " (job " + job.id + " of " + sweep.file + ")");
    }
  };
  for (const SweepJob& job : expand_sweep(sweep)) {
    std::vector<std::string> train = job.train_overrides;
    train.insert(train.end(), job.overrides.begin(), job.overrides.end());
    check(job.train_scenario, train, true, job);
    check(sweep.eval_scenario, job.overrides, false, job);
  }
  diagnostics.throw_if_any();
}

std::vector<SweepJob> expand_sweep(const SweepConfig& sweep) {
  std::vector<SweepJob> jobs(1);
  jobs[0].train_scenario = sweep.train_scenario;
  jobs[0].train_overrides = sweep.train_overrides;
  for (const SweepAxis& axis : sweep.axes) {
    std::vector<SweepJob> next;
    for (const SweepJob& job : jobs)
      for (size_t v = 0; v < axis.values.size(); ++v) {
        SweepJob j = job;
        j.labels.emplace_back(axis.key, axis.labels[v]);
        if (!j.id.empty()) j.id.push_back('_');
        if (axis.key == "seed") {
          j.id.append("seed");
        } else if (axis.key != "scenario" && !axis.labels_given) {
          j.id.append(folder_safe(axis.key));
          j.id.push_back('=');
        }
        j.id.append(folder_safe(axis.labels[v]));
        if (axis.key == "scenario")
          j.train_scenario = axis.values[v];
        else if (axis.key == "seed")
          j.seed = std::stoull(axis.values[v]);
        else
          j.overrides.push_back(axis.key + "=" + axis.values[v]);
        next.push_back(std::move(j));
      }
    jobs = std::move(next);
  }
  for (uint32_t i = 0; i < jobs.size(); ++i) jobs[i].index = i;
  return jobs;
}

std::vector<SweepJob> shard(const std::vector<SweepJob>& jobs, uint32_t index, uint32_t count) {
  std::vector<SweepJob> mine;
  for (const auto& job : jobs)
    if (job.index % count == index) mine.push_back(job);
  return mine;
}

std::pair<uint32_t, uint32_t> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      size_t used_i = 0, used_n = 0;
      const unsigned long i = std::stoul(text.substr(0, slash), &used_i);
      const unsigned long n = std::stoul(text.substr(slash + 1), &used_n);
      if (used_i == slash && used_n == text.size() - slash - 1 && n > 0 && i < n)
        return {static_cast<uint32_t>(i), static_cast<uint32_t>(n)};
    }
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--shard " + text + ": expected I/N with 0 <= I < N, e.g. 3/30");
}

bool job_done(const std::string& sweep_dir, const SweepJob& job) {
  return fs::exists(fs::path(sweep_dir) / job.id / "DONE");
}

std::vector<JobStep> job_steps(const SweepConfig& sweep, const SweepJob& job, const std::string& job_dir,
                               const std::string& recoil) {
  const fs::path train_dir = fs::path(job_dir) / "train";
  const std::string threads = "scenario.threads=" + std::to_string(sweep.threads_per_job);
  // A job's budget is threads_per_job: a population (train.population) in it
  // trains its members one at a time, not cores / threads at once in each of
  // sweep.parallel jobs. Before the sweep's train_overrides, which may set it.
  JobStep train{"train", {recoil, "train", job.train_scenario, "--out", train_dir.string(), "--seed",
                          std::to_string(job.seed), "--set", threads, "--set", "train.population_parallel=1"}};
  // A population (train.population) keeps its checkpoints in its members' folders.
  if (fs::exists(train_dir / "checkpoint.pt") || fs::exists(train_dir / "member_1" / "checkpoint.pt"))
    train.argv.push_back("--resume");
  for (const auto& o : job.train_overrides) train.argv.insert(train.argv.end(), {"--set", o});
  for (const auto& o : job.overrides) train.argv.insert(train.argv.end(), {"--set", o});
  JobStep eval{"eval", {recoil, "eval", sweep.eval_scenario, "--policy", job.id + "=" + (train_dir / "policy.pt").string(),
                        "--episodes", std::to_string(sweep.episodes), "--no-plots", "--out",
                        (fs::path(job_dir) / "eval").string(), "--set", threads}};
  for (const auto& o : job.overrides) eval.argv.insert(eval.argv.end(), {"--set", o});
  return {train, eval};
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

std::string job_command_line(const std::vector<JobStep>& steps, const std::string& log) {
  std::ostringstream line;  // (a stream: GCC 12 warns falsely on chained string +)
  for (size_t s = 0; s < steps.size(); ++s) {
    if (s) line << " && ";
    for (size_t i = 0; i < steps[s].argv.size(); ++i) line << (i ? " " : "") << shell_quote(steps[s].argv[i]);
    line << " >> " << shell_quote(log) << " 2>&1";
  }
  return line.str();
}

JobResult run_sweep_job(const SweepConfig& sweep, const SweepJob& job, const std::string& sweep_dir,
                        const std::string& recoil) {
  const fs::path job_dir = fs::path(sweep_dir) / job.id;
  fs::create_directories(job_dir);
  pid_t holder = 0;
  std::optional<FolderLock> lock = FolderLock::try_acquire(job_dir.string(), &holder);
  if (!lock)
    return {JobOutcome::busy, "its folder is locked by another process" +
                                  (holder > 0 ? " (pid " + std::to_string(holder) + ")" : std::string())};
  if (job_done(sweep_dir, job)) return {JobOutcome::done, "already done"};  // finished while we waited for the lock
  {
    toml::table labels;
    for (const auto& [key, label] : job.labels) labels.insert_or_assign(key, label);
    toml::table record{{"id", job.id}, {"index", static_cast<int64_t>(job.index)}, {"labels", labels}};
    std::ofstream(job_dir / "job.toml") << record << "\n";
  }
  const std::string log = (job_dir / "log.txt").string();
  bool diverged = false;
  for (const JobStep& step : job_steps(sweep, job, job_dir.string(), recoil)) {
    if (stop_requested()) return {JobOutcome::interrupted, "before " + step.name};
    std::ofstream(log, std::ios::app) << "$ " << job_command_line({step}, log) << "\n";
    const ChildResult r = run_child(step.argv, log, lock->fd());
    if (r.stopped_on_request())
      return {JobOutcome::interrupted, step.name + " stopped (" + r.describe() + ")"};
    if (step.name == "eval" && r.exit_code == 3) {
      diverged = true;
      continue;
    }
    if (!r.ok()) return {JobOutcome::failed, step.name + " failed (" + r.describe() + ")"};
  }
  std::ofstream(job_dir / "DONE") << "ok\n";
  return {diverged ? JobOutcome::diverged : JobOutcome::done, ""};
}

}  // namespace recoil::pipeline
