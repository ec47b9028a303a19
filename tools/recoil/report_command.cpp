// `recoil report DIR` collects a finished sweep into tables of mean ±
// standard deviation over seeds (core/src/pipeline/sweep_report.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "recoil/pipeline/sweep_report.hpp"

namespace recoil::cli {

namespace {

struct ReportArgs {
  std::string sweep_dir;
  std::string out_dir;  // empty: the tables and figure go into the sweep folder
  bool require_complete = false;
};

int report(const ReportArgs& args) {
  const std::string& sweep_dir = args.sweep_dir;
  const std::string& out_option = args.out_dir;
  try {
    const pipeline::SweepReport r = pipeline::write_sweep_report(
        sweep_dir, out_option,
        [](const std::string& line) { std::fprintf(stderr, "recoil report: warning: %s\n", line.c_str()); },
        [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }, args.require_complete);
    const std::string out_dir = out_option.empty() ? sweep_dir : out_option;
    std::printf("%s\n%s; %zu not finished, %zu unreadable left out -> %s/report.md%s%s\n", r.table.c_str(),
                r.coverage.c_str(), r.missing, r.unreadable, out_dir.c_str(), r.figure.empty() ? "" : ", ",
                r.figure.c_str());
    return 0;
  } catch (const std::exception& e) {
    print_error("report", e.what());
    return 1;
  }
}

}  // namespace

Command register_report(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand("report", "Tables (mean ± std over seeds) of a finished sweep");
  cmd->add_option("dir", args->sweep_dir, "Sweep folder")->required();
  cmd->add_option("--out", args->out_dir, "Folder for report.md, summary.csv, p_norm.png (default: DIR)");
  cmd->add_flag("--require-complete", args->require_complete,
                "Exit 1 unless every job of DIR/jobs.csv is finished and readable");
  return {cmd, [args] { return report(*args); }, true};
}

}  // namespace recoil::cli
