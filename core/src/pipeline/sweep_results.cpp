#include "recoil/pipeline/sweep_results.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "recoil/core/input_file.hpp"

namespace recoil::pipeline {

namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, separator);) cells.push_back(cell);
  if (!line.empty() && line.back() == separator) cells.emplace_back();
  return cells;
}

// The whole cell must be a number: "0.25", "1e-3", "inf", "-inf", "nan".
bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::map<std::string, double> read_job_metrics(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("no eval/metrics.csv");
  std::ifstream in = open_input_file(path, "metrics table", kMaxRunTableBytes);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  if (lines.size() != 2)
    throw std::runtime_error("eval/metrics.csv: expected a header and one row, found " + std::to_string(lines.size()) +
                             " lines");
  const std::vector<std::string> columns = split(lines[0], ','), cells = split(lines[1], ',');
  if (columns.size() != cells.size())
    throw std::runtime_error("eval/metrics.csv: " + std::to_string(columns.size()) + " columns but " +
                             std::to_string(cells.size()) + " cells");
  std::map<std::string, double> metrics;
  for (size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] == "policy") continue;
    double value = 0;
    if (!parse_number(cells[c], value))
      throw std::runtime_error("eval/metrics.csv: " + columns[c] + " = '" + cells[c] + "' is not a number");
    metrics[columns[c] == "crashed" ? "lost" : columns[c]] = value;  // "crashed": the column's name before it was renamed
  }
  for (const char* required : {"p_x", "p_y", "p_z", "p_norm", "effort"})
    if (!metrics.count(required)) throw std::runtime_error(std::string("eval/metrics.csv: no column ") + required);
  return metrics;
}

SweepResults collect_sweep_results(const std::string& sweep_dir) {
  const fs::path list = fs::path(sweep_dir) / "jobs.csv";
  if (!fs::exists(list)) throw std::runtime_error(list.string() + ": not found: not a sweep folder (`recoil sweep` writes it)");
  std::ifstream in = open_input_file(list.string(), "sweep job list", kMaxRunTableBytes);
  SweepResults results;
  std::string line;
  std::getline(in, line);
  if (line.rfind("index,id,", 0) != 0) throw std::runtime_error(list.string() + ":1: not a jobs.csv header");
  size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    // index,id,...: the later fields (overrides) may hold commas; ids never do.
    const std::vector<std::string> cells = split(line, ',');
    double index = 0;
    if (cells.size() < 2 || !parse_number(cells[0], index) || cells[1].empty())
      throw std::runtime_error(list.string() + ":" + std::to_string(row) + ": expected index,id,...");
    ++results.jobs;
    const std::string id = cells[1];
    const fs::path job_dir = fs::path(sweep_dir) / id;
    if (!fs::exists(job_dir / "DONE")) {
      results.missing.push_back(id);
      continue;
    }
    FinishedJob job;
    job.index = static_cast<uint32_t>(index);
    job.id = id;
    try {
      toml::table record;
      try {
        const std::string file = (job_dir / "job.toml").string();
        record = toml::parse(read_input_file(file, "job record", kMaxScenarioFileBytes), file);
      } catch (const toml::parse_error& e) {
        throw std::runtime_error("job.toml: " + std::string(e.description()));
      }
      if (const toml::table* labels = record["labels"].as_table())
        for (const auto& [key, value] : *labels) job.labels.emplace_back(std::string(key.str()), value.value_or(std::string()));
      job.metrics = read_job_metrics((job_dir / "eval" / "metrics.csv").string());
    } catch (const std::exception& e) {
      results.unreadable.emplace_back(id, e.what());
      continue;
    }
    results.finished.push_back(std::move(job));
  }
  return results;
}

}  // namespace recoil::pipeline
