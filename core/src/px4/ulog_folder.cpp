#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "recoil/px4/ulog_flight_log.hpp"

namespace recoil::px4 {

namespace fs = std::filesystem;

FlightLogFolder::FlightLogFolder(const std::string& run_dir)
    : final_((fs::path(run_dir) / "ulog").string()), partial_((fs::path(run_dir) / "ulog.partial").string()) {
  std::error_code ec;
  fs::remove_all(partial_, ec);
  fs::create_directories(partial_);
}

FlightLogFolder::~FlightLogFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void FlightLogFolder::write(const std::string& file_stem, const FlightLogSetup& setup,
                            const std::vector<TimeseriesRow>& rows, const std::string& how_it_ended) {
  const std::string path = (fs::path(partial_) / (file_stem + ".ulg")).string();
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  FlightLogWriter log(out, setup);
  for (const TimeseriesRow& row : rows) log.add_step(row);
  log.finish(how_it_ended);
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed (disk full?)");
  ++files_;
}

void FlightLogFolder::commit() {
  std::error_code ec;
  fs::remove_all(final_, ec);
  fs::rename(partial_, final_);
  committed_ = true;
}

std::string flight_log_file_stem(const std::string& policy, const std::string& episode) {
  std::string out;
  for (char c : policy + "_" + episode)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  return out;
}

}  // namespace recoil::px4
