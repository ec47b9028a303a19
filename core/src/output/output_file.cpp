#include "recoil/core/output_file.hpp"

#include "recoil/core/atomic_write.hpp"
#include "recoil/core/number_text.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace recoil {

namespace {

// The temporary paths of the OutputFiles alive, for the signal handler.
constexpr int kMaxOpenOutputs = 64;
std::atomic<const char*> open_outputs[kMaxOpenOutputs];

void track(const char* path) {
  for (auto& slot : open_outputs) {
    const char* expected = nullptr;
    if (slot.compare_exchange_strong(expected, path)) return;
  }
}

void untrack(const char* path) {
  for (auto& slot : open_outputs) {
    const char* expected = path;
    if (slot.compare_exchange_strong(expected, nullptr)) return;
  }
}

// Whether `path` ends with ".partial.<this process's pid>": the only names
// the handlers remove, so that even a corrupted registry cannot make them
// delete anything else. Async-signal-safe.
bool names_own_partial(const char* path) {
  char suffix[32] = ".partial.";
  char digits[16];
  int n = 0;
  for (pid_t pid = ::getpid(); pid > 0 && n < 15; pid /= 10) digits[n++] = static_cast<char>('0' + pid % 10);
  size_t at = 9;
  while (n > 0) suffix[at++] = digits[--n];
  suffix[at] = '\0';
  const size_t length = ::strnlen(path, 4096);
  return length > at && length < 4096 && std::memcmp(path + length - at, suffix, at) == 0;
}

// The messages of the stop handler, composed before any signal can come.
char interrupted_message[3][160];

extern "C" void remove_partials_and_exit(int signal) {
  remove_partial_outputs_of_this_process();
  const char* message = interrupted_message[signal == SIGTERM ? 1 : signal == SIGHUP ? 2 : 0];
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, message, ::strlen(message));
  ::_exit(kExitStopped);
}

}  // namespace

void remove_partial_outputs_of_this_process() noexcept {
  for (auto& slot : open_outputs)
    if (const char* path = slot.load(); path && names_own_partial(path)) ::unlink(path);
}

OutputFile::OutputFile(std::string path)
    : path_(std::move(path)), temporary_path_(path_ + ".partial." + std::to_string(::getpid())) {
  remove_stale_partials(path_);
  track(temporary_path_.c_str());
  stream_.open(temporary_path_, std::ios::binary | std::ios::trunc);
  if (!stream_) {
    untrack(temporary_path_.c_str());
    throw std::runtime_error(path_ + ": cannot write");
  }
}

OutputFile::~OutputFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_path_, ec);
  }
  untrack(temporary_path_.c_str());
}

void remove_partial_outputs_on_stop_signals(const std::string& command) {
  const char* names[3] = {"SIGINT", "SIGTERM", "SIGHUP"};
  for (int i = 0; i < 3; ++i)
    std::snprintf(interrupted_message[i], sizeof interrupted_message[i],
                  "\nrecoil %s: interrupted by %s: stopped, its temporary files removed\n", command.substr(0, 40).c_str(),
                  names[i]);
  struct sigaction action {};
  action.sa_handler = remove_partials_and_exit;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);  // a sweep's eval step whose sweep was killed
}

uint64_t free_bytes_at(const std::string& path) {
  std::filesystem::path p = std::filesystem::absolute(path);
  std::error_code ec;
  while (!p.empty() && !std::filesystem::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  struct statvfs info {};
  if (::statvfs(p.c_str(), &info) != 0 || info.f_blocks == 0) return UINT64_MAX;
  return static_cast<uint64_t>(info.f_bavail) * info.f_frsize;
}

void check_output_folder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) throw std::runtime_error(dir + ": exists and is not a folder (give a folder to write into)");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw std::runtime_error(dir + ": cannot write into this folder: " + std::strerror(errno));
    return;
  }
  // The first missing folder on the way: made and removed again, so that
  // what mkdir would say (a file in the way, no permission, a pseudo
  // filesystem) is said now, before the work.
  fs::path missing = fs::absolute(dir, ec).lexically_normal();
  if (missing.has_filename() == false) missing = missing.parent_path();
  while (missing.has_parent_path() && missing.parent_path() != missing && !fs::exists(missing.parent_path(), ec))
    missing = missing.parent_path();
  const fs::path parent = missing.parent_path();
  if (fs::exists(parent, ec) && !fs::is_directory(parent, ec))
    throw std::runtime_error(dir + ": cannot create the folder: " + parent.string() + " is a file");
  if (::mkdir(missing.c_str(), 0777) != 0) {
    if (errno == ENOENT)  // the parent exists: a pseudo filesystem such as /proc
      throw std::runtime_error(dir + ": cannot create the folder: " + parent.string() + " takes no new folders");
    throw std::runtime_error(dir + ": cannot create the folder: " + std::strerror(errno));
  }
  ::rmdir(missing.c_str());
}

std::string byte_size_text(uint64_t bytes) {
  static const char* const units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  double value = static_cast<double>(bytes);
  size_t unit = 0;
  while (value >= 999.5 && unit + 1 < std::size(units)) {
    value /= 1000.0;
    ++unit;
  }
  if (unit == 0) return std::to_string(bytes) + " B";
  return number_text(value, NumberFormat::significant(3)) + " " + units[unit];
}

std::string shortfall_text(uint64_t needed_bytes, uint64_t free_bytes) {
  std::string needed = byte_size_text(needed_bytes), available = byte_size_text(free_bytes);
  if (needed == available) {
    needed = std::to_string(needed_bytes) + " bytes";
    available = std::to_string(free_bytes) + " bytes";
  }
  return "about " + needed + ", but only " + available + " are free";
}

void OutputFile::commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok) throw std::runtime_error(path_ + ": write failed");
  std::filesystem::rename(temporary_path_, path_);
  committed_ = true;
}

}  // namespace recoil
