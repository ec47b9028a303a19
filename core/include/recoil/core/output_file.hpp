// A result file written beside its final name (PATH.partial.<pid>) and renamed
// into place only when complete, so a failed run never leaves a file that
// looks like a result. Opening one removes the PATH.partial.* files of
// writers that were killed.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace recoil {

class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();  // removes the temporary file unless commit() was called
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::ofstream& stream() { return stream_; }
  const std::string& path() const { return path_; }  // the final name
  void commit();  // flush, close, rename into place; throws on I/O failure

 private:
  std::string path_, temporary_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// SIGINT/SIGTERM (and SIGHUP) handlers that remove the temporary files of every OutputFile
// still open, write "recoil <command>: interrupted by SIGINT: ..." and exit
// with kExitStopped, the README's "interrupted" (for commands without a clean
// stop of their own: rollout, eval, run, report, tune). Nothing they would
// have written is left half-written: files already complete stay.
void remove_partial_outputs_on_stop_signals(const std::string& command);

// The exit code of a command stopped by SIGINT/SIGTERM (the same 4 as
// kExitInterrupted, child_process.hpp).
inline constexpr int kExitStopped = 4;

// Removes the temporary file of every OutputFile of this process still open
// (only names PATH.partial.<this pid>). Async-signal-safe: for the handlers
// of the stop and crash signals.
void remove_partial_outputs_of_this_process() noexcept;

// Free bytes for an unprivileged writer on the filesystem holding `path`
// (or its nearest existing parent); max() if unknown (a pseudo filesystem
// such as /proc reports no blocks at all).
uint64_t free_bytes_at(const std::string& path);

// Throws std::runtime_error "DIR: why" unless `dir` is a folder recoil can
// write into, or one it can create: a regular file there, a parent that is a
// file, or a place where mkdir fails (/proc/x, a read-only or forbidden
// folder) is said before any work. Creates nothing (a trial folder is removed).
void check_output_folder(const std::string& dir);

// A byte count for people, in the unit that fits: "950 B", "41.2 MB", "3.05 GB".
std::string byte_size_text(uint64_t bytes);

// "about A, but only B are free": A and B in their own units, and exact
// byte counts if the rounded texts would read the same.
std::string shortfall_text(uint64_t needed_bytes, uint64_t free_bytes);

}  // namespace recoil
