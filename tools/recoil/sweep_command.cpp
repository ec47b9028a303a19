// `recoil sweep` runs a sweep's jobs (train, then evaluate under the paper's
// protocol) as parallel local processes, skipping finished jobs; --shard I/N
// runs one share; --emit-slurm writes a job-array script whose task i runs
// shard i/N. `recoil report DIR` collects a finished sweep into tables of
// mean ± standard deviation over seeds.
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "plots.hpp"
#include "recoil/core/child_process.hpp"
#include "recoil/core/evaluation.hpp"
#include "recoil/core/data_dictionary.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/sweep.hpp"
#include "recoil/core/sweep_results.hpp"

namespace recoil::cli {

namespace {

namespace fs = std::filesystem;

std::string self_executable() { return fs::read_symlink("/proc/self/exe").string(); }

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

int sweep(const SweepArgs& args) {
  try {
    const Sweep sweep = load_sweep(args.file);
    const std::vector<SweepJob> all_jobs = expand_sweep(sweep);
    const std::string out_dir = args.out_dir.empty() ? "runs/" + sweep.name : args.out_dir;
    fs::create_directories(out_dir);
    {
      // Renamed into place: the tasks of a job array write it at the same time.
      OutputFile list((fs::path(out_dir) / "jobs.csv").string());
      list.stream() << "index,id,train_scenario,seed,overrides,train_overrides\n";
      for (const auto& job : all_jobs) {
        list.stream() << job.index << ',' << job.id << ',' << job.train_scenario << ',' << job.seed << ','
                      << space_separated(job.overrides) << ',' << space_separated(job.train_overrides) << '\n';
      }
      list.commit();
      // What the report names the sweep by, and the settings every job shares.
      OutputFile about((fs::path(out_dir) / "sweep.toml").string());
      toml::array overrides;
      for (const auto& o : sweep.train_overrides) overrides.push_back(o);
      about.stream() << "# Written by `recoil sweep`; `recoil report` reads it.\n"
                     << toml::table{{"name", sweep.name}, {"file", args.file},
                                    {"train_overrides", std::move(overrides)}}
                     << "\n";
      about.commit();
      write_provenance(out_dir, {});  // the build and the command line; each job's folders have their own
    }
    const std::string recoil = self_executable();
    if (args.emit_slurm) {
      const fs::path script = fs::path(out_dir) / "sweep.sbatch";
      std::ofstream s(script);
      s << "#!/bin/bash\n# " << all_jobs.size() << " jobs of sweep '" << sweep.name << "' from " << args.file
        << "; one array task per job.\n#SBATCH --job-name=recoil-" << sweep.name << "\n#SBATCH --array=0-"
        << all_jobs.size() - 1 << "\n#SBATCH --cpus-per-task=" << std::max(1u, sweep.threads_per_job)
        << "\n#SBATCH --output=" << fs::absolute(out_dir).string() << "/slurm-%a.out\n"
        << "exec " << shell_quote(recoil) << " sweep " << shell_quote(fs::absolute(args.file).string()) << " --out "
        << shell_quote(fs::absolute(out_dir).string()) << " --shard \"$SLURM_ARRAY_TASK_ID/" << all_jobs.size()
        << "\"\n";
      std::printf("wrote %s (%zu array tasks): sbatch %s\n", script.c_str(), all_jobs.size(), script.c_str());
      return 0;
    }
    std::vector<SweepJob> jobs = all_jobs;
    if (!args.shard.empty()) {
      const auto [index, count] = parse_shard(args.shard);
      jobs = shard(all_jobs, index, count);
    }
    std::vector<SweepJob> todo;
    for (const auto& job : jobs)
      if (!job_done(out_dir, job)) todo.push_back(job);
    std::printf("sweep %s: %zu jobs (%zu in this share), %zu already done, %zu to run, %u at a time -> %s\n",
                sweep.name.c_str(), all_jobs.size(), jobs.size(), jobs.size() - todo.size(), todo.size(),
                args.parallel ? args.parallel : sweep.parallel, out_dir.c_str());
    std::fflush(stdout);  // before the progress lines on stderr, also when stdout is a file
    if (args.dry_run) {
      for (const auto& job : todo) {
        const fs::path job_dir = fs::path(out_dir) / job.id;
        std::printf("%s\n", job_command_line(job_steps(sweep, job, job_dir.string(), recoil), (job_dir / "log.txt").string()).c_str());
      }
      return 0;
    }

    // Ctrl-C / SIGTERM: the running jobs checkpoint and stop, no new job starts.
    forward_stop_signals_to_children(
        "\nrecoil sweep: stopping: the running jobs checkpoint and stop (Ctrl-C again stops them at once); "
        "run the same command again to resume\n");
    std::atomic<size_t> next{0}, finished{0};
    std::map<JobOutcome, size_t> outcomes;
    std::mutex print;
    const auto start = std::chrono::steady_clock::now();
    auto worker = [&] {
      for (size_t i = next++; i < todo.size() && !stop_requested(); i = next++) {
        const SweepJob& job = todo[i];
        JobResult result;
        try {
          result = run_sweep_job(sweep, job, out_dir, recoil);
        } catch (const std::exception& e) {
          result = {JobOutcome::failed, e.what()};
        }
        const size_t done = ++finished;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::lock_guard lock(print);
        ++outcomes[result.outcome];
        const bool see_log = result.outcome == JobOutcome::failed || result.outcome == JobOutcome::diverged;
        std::fprintf(stderr, "sweep: %s %s (%zu/%zu, %.0f s, ETA %.0f s)%s%s%s\n", job.id.c_str(),
                     outcome_text(result.outcome), done, todo.size(), elapsed, elapsed / done * (todo.size() - done),
                     result.detail.empty() ? "" : ": ", result.detail.c_str(),
                     see_log ? (" see " + (fs::path(out_dir) / job.id / "log.txt").string()).c_str() : "");
      }
    };
    std::vector<std::thread> workers;
    const unsigned parallel = args.parallel ? args.parallel : sweep.parallel;
    for (unsigned p = 0; p < std::min<size_t>(parallel, std::max<size_t>(1, todo.size())); ++p) workers.emplace_back(worker);
    for (auto& w : workers) w.join();
    if (stop_requested() || outcomes[JobOutcome::interrupted] > 0) {
      std::fprintf(stderr,
                   "recoil sweep: interrupted: %zu of %zu jobs done, %zu stopped with their checkpoints; run the same "
                   "command again to resume\n",
                   outcomes[JobOutcome::done] + outcomes[JobOutcome::diverged], todo.size(),
                   outcomes[JobOutcome::interrupted]);
      return kExitInterrupted;
    }
    if (outcomes[JobOutcome::failed] > 0 || outcomes[JobOutcome::busy] > 0) {
      if (outcomes[JobOutcome::failed] > 0)
        print_error("sweep", std::to_string(outcomes[JobOutcome::failed]) + " of " + std::to_string(todo.size()) +
                                 " jobs failed; run the same command again to retry them");
      if (outcomes[JobOutcome::busy] > 0)
        print_error("sweep", std::to_string(outcomes[JobOutcome::busy]) +
                                 " jobs are being run by another process (their folders are locked); not run here");
      return 1;
    }
    std::printf("sweep %s: all jobs done; `recoil report %s` for the tables\n", sweep.name.c_str(), out_dir.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("sweep", e.what());
    return 1;
  }
}

int report(const std::string& sweep_dir, const std::string& out_option, bool require_complete) {
  try {
    struct Row {
      std::vector<std::pair<std::string, std::string>> group;  // labels without the seed
      std::map<std::string, std::vector<double>> metrics;      // per metric, one value per seed
    };
    const SweepResults results = collect_sweep_results(sweep_dir);
    std::vector<Row> rows;
    const size_t jobs = results.finished.size();
    const std::vector<std::string> names = {"p_x", "p_y", "p_z", "p_norm", "effort", "peak_m", "recovery_s",
                                            "pitch_at_shot_deg"};
    // Counted over all seeds, not averaged: a seed whose policy loses the airframe shows here.
    const std::vector<std::string> counts = {"episodes", "lost"};
    for (const FinishedJob& job : results.finished) {
      std::vector<std::pair<std::string, std::string>> group;
      for (const auto& [key, label] : job.labels)
        if (key != "seed") group.emplace_back(key, label);
      auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) { return r.group == group; });
      if (it == rows.end()) {
        rows.push_back({group, {}});
        it = rows.end() - 1;
      }
      for (const auto& [column, value] : job.metrics)
        if (std::find(names.begin(), names.end(), column) != names.end() ||
            std::find(counts.begin(), counts.end(), column) != counts.end())
          it->metrics[column].push_back(value);
    }
    // Every job of jobs.csv is accounted for: the ones left out are named.
    std::string left_out;
    for (const auto& id : results.missing) left_out += (left_out.empty() ? "" : ", ") + id + " (not finished)";
    for (const auto& [id, why] : results.unreadable) left_out += (left_out.empty() ? "" : ", ") + id + " (unreadable: " + why + ")";
    const std::string coverage = std::to_string(jobs) + " of " + std::to_string(results.jobs) + " jobs";
    if (!left_out.empty()) std::fprintf(stderr, "recoil report: warning: %s; left out: %s\n", coverage.c_str(), left_out.c_str());
    if (rows.empty()) throw std::runtime_error(sweep_dir + ": no finished job of " + std::to_string(results.jobs) + " (a job folder with DONE and eval/metrics.csv)");

    // The sweep's name and shared training settings (sweep.toml); a folder
    // from before that file: its folder name.
    std::string sweep_name = fs::path(sweep_dir).filename().string();
    std::vector<std::string> shared_overrides;
    if (fs::is_regular_file(fs::path(sweep_dir) / "sweep.toml")) {
      const toml::table about = toml::parse_file((fs::path(sweep_dir) / "sweep.toml").string());
      sweep_name = about["name"].value_or(sweep_name);
      if (const toml::array* o = about["train_overrides"].as_array())
        for (const auto& v : *o) shared_overrides.push_back(v.value_or(std::string()));
    }
    const std::string out_dir = out_option.empty() ? sweep_dir : out_option;
    fs::create_directories(out_dir);
    OutputFile summary(out_dir + "/summary.csv");
    OutputFile report(out_dir + "/report.md");
    std::ostringstream table;
    std::vector<std::string> group_keys;
    for (const auto& [key, label] : rows[0].group) group_keys.push_back(key);
    for (const auto& key : group_keys) {
      table << "| " << key << " ";
      summary.stream() << key << ',';
    }
    table << "| seeds | p_x (m) | p_y (m) | p_z (m) | ‖p‖ (m) | Σ_u | peak (m) | recovery (s) | pitch at shot (deg) | "
             "lost episodes |\n|";
    summary.stream() << "seeds";
    for (const auto& n : names) summary.stream() << ',' << n << ',' << n << "_std";
    summary.stream() << ",episodes,lost\n";
    for (size_t k = 0; k < group_keys.size() + 10; ++k) table << "---|";
    table << '\n';
    char buffer[64];
    auto cell = [&](const Spread& s, int precision) {
      std::snprintf(buffer, sizeof buffer, "%.*f ± %.*f", precision, s.mean, precision, s.std);
      return std::string(buffer);
    };
    for (const auto& row : rows) {
      for (const auto& [key, label] : row.group) {
        table << "| " << label << " ";
        summary.stream() << label << ',';
      }
      const size_t seeds = row.metrics.empty() ? 0 : row.metrics.begin()->second.size();
      table << "| " << seeds;
      summary.stream() << seeds;
      for (const auto& n : names) {
        const auto found = row.metrics.find(n);
        // Recovery over the seeds in which some episode settled (a finite time).
        const Spread s = found == row.metrics.end() ? Spread{}
                         : n == "recovery_s"        ? finite_spread(found->second)
                                                    : spread(found->second);
        summary.stream() << ',' << s.mean << ',' << s.std;
        if (found == row.metrics.end()) {
          table << " | –";
          continue;
        }
        table << " | " << cell(s, n == "effort" ? 0 : n == "pitch_at_shot_deg" ? 1 : n == "peak_m" || n == "recovery_s" ? 2 : 3);
      }
      const auto total = [&](const char* n) {
        const auto found = row.metrics.find(n);
        double sum = 0;
        if (found != row.metrics.end())
          for (double v : found->second) sum += v;
        return static_cast<long>(sum);
      };
      if (row.metrics.count("lost") && row.metrics.count("episodes"))
        table << " | " << total("lost") << " of " << total("episodes");
      else
        table << " | –";
      table << " |\n";
      summary.stream() << ',' << total("episodes") << ',' << total("lost") << '\n';
    }
    // A grid over two axes (the paper's Table III shape): ‖p‖ / Σ_u, first axis down, second across.
    if (group_keys.size() == 2) {
      std::vector<std::string> down, across;
      for (const auto& row : rows) {
        if (std::find(down.begin(), down.end(), row.group[0].second) == down.end()) down.push_back(row.group[0].second);
        if (std::find(across.begin(), across.end(), row.group[1].second) == across.end())
          across.push_back(row.group[1].second);
      }
      table << "\n‖p‖ (m) / Σ_u, means over seeds:\n\n| " << group_keys[0] << " \\ " << group_keys[1] << " |";
      for (const auto& a : across) table << ' ' << a << " |";
      table << "\n|---|";
      for (size_t k = 0; k < across.size(); ++k) table << "---|";
      table << '\n';
      for (const auto& d : down) {
        table << "| " << d << " |";
        for (const auto& a : across) {
          const auto row = std::find_if(rows.begin(), rows.end(),
                                        [&](const Row& r) { return r.group[0].second == d && r.group[1].second == a; });
          if (row == rows.end() || !row->metrics.count("p_norm") || !row->metrics.count("effort")) {
            table << " – |";
            continue;
          }
          std::snprintf(buffer, sizeof buffer, " %.3f / %.0f |", spread(row->metrics.at("p_norm")).mean,
                        spread(row->metrics.at("effort")).mean);
          table << buffer;
        }
        table << '\n';
      }
    }
    report.stream() << "# Sweep " << sweep_name << "\n\n`recoil report " << sweep_dir
                    << "`: " << coverage << (results.complete() ? "" : " (INCOMPLETE)")
                    << "; mean ± sample standard deviation (n − 1) over training seeds of the "
                    << "per-policy means over evaluation episodes. Recovery: over the seeds in which an episode "
                    << "settled; lost episodes: summed over seeds.\n\n";
    if (!shared_overrides.empty()) {
      report.stream() << "Every job's training also sets:";
      for (const auto& o : shared_overrides) report.stream() << " `" << o << "`";
      report.stream() << "\n\n";
    }
    report.stream() << table.str() << "\n";
    if (!left_out.empty()) report.stream() << "Left out of the tables: " << left_out << "\n";
    // The figure: ‖p‖ against the last axis, a line per value of the first.
    std::string figure;
    if (group_keys.size() == 1 || group_keys.size() == 2) {
      std::vector<SweepSeries> series;
      for (const auto& row : rows) {
        const std::string name = group_keys.size() == 2 ? row.group[0].second : "";
        auto it = std::find_if(series.begin(), series.end(), [&](const SweepSeries& x) { return x.name == name; });
        if (it == series.end()) {
          series.push_back({name, {}, {}, {}});
          it = series.end() - 1;
        }
        const auto found = row.metrics.find("p_norm");
        if (found == row.metrics.end()) continue;
        const Spread s = spread(found->second);
        it->labels.push_back(row.group.back().second);
        it->mean_m.push_back(s.mean);
        it->std_m.push_back(s.std);
      }
      try {
        figure = write_sweep_plot(out_dir, "Sweep " + sweep_name + ": position error",
                                  group_keys.back(), series);
        report.stream() << "![‖p‖ against " << group_keys.back() << "](p_norm.png)\n";
      } catch (const std::exception& e) {
        std::fprintf(stderr, "report: no figure: %s\n", e.what());
      }
    }
    // Jobs evaluated with the aim metrics (metrics.csv's aim_error_deg):
    // p_x against the aim error, one point per job.
    std::vector<ParetoPoint> pareto;
    for (const FinishedJob& job : results.finished) {
      const auto aim = job.metrics.find("aim_error_deg"), p_x = job.metrics.find("p_x");
      if (aim == job.metrics.end() || p_x == job.metrics.end() || !std::isfinite(aim->second)) continue;
      std::string series;
      for (const auto& [key, label] : job.labels)
        if (key != "seed") series += (series.empty() ? "" : ", ") + key + " = " + label;
      pareto.push_back({series, p_x->second, aim->second});
    }
    if (!pareto.empty()) {
      // The aim at the shot per group, over seeds (jobs evaluated without a shot are left out).
      report.stream() << "\nAim at the shot, mean ± std over seeds of each seed's mean over the episodes with a shot:\n\n| group | seeds | aim error (deg) | miss (m) |\n|---|---|---|---|\n";
      std::vector<std::string> groups;
      for (const auto& p : pareto)
        if (std::find(groups.begin(), groups.end(), p.series) == groups.end()) groups.push_back(p.series);
      for (const auto& group : groups) {
        std::vector<double> aim, miss;
        for (const FinishedJob& job : results.finished) {
          std::string series;
          for (const auto& [key, label] : job.labels)
            if (key != "seed") series += (series.empty() ? "" : ", ") + key + " = " + label;
          const auto a = job.metrics.find("aim_error_deg"), m = job.metrics.find("miss_m");
          if (series != group || a == job.metrics.end() || !std::isfinite(a->second)) continue;
          aim.push_back(a->second);
          if (m != job.metrics.end()) miss.push_back(m->second);
        }
        report.stream() << "| " << (group.empty() ? "all" : group) << " | " << aim.size() << " | " << cell(spread(aim), 2)
                        << " | " << cell(spread(miss), 3) << " |\n";
      }
      try {
        const std::string png = write_pareto_plot(out_dir, "Sweep " + sweep_name + ": p_x against the aim error at the shot, one point per job", pareto);
        report.stream() << "\n![p_x against the aim error at the shot, one point per job](aim_pareto.png)\n";
        figure += (figure.empty() ? "" : ", ") + png;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "report: no aim figure: %s\n", e.what());
      }
    }
    summary.commit();
    write_data_dictionary(out_dir, {"summary.csv"});
    report.commit();
    std::printf("%s\n%s; %zu not finished, %zu unreadable left out -> %s/report.md%s%s\n", table.str().c_str(),
                coverage.c_str(), results.missing.size(), results.unreadable.size(), out_dir.c_str(),
                figure.empty() ? "" : ", ", figure.c_str());
    if (require_complete && !results.complete()) {
      print_error("report", sweep_dir + ": incomplete: " + coverage + " finished and readable (--require-complete)");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    print_error("report", e.what());
    return 1;
  }
}

}  // namespace recoil::cli
