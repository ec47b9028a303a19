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
  void commit();  // flush, close, rename into place; throws on I/O failure

 private:
  std::string path_, temporary_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// SIGINT/SIGTERM handlers that remove the temporary files of every OutputFile
// still open, then end the process by the same signal (for commands without a
// clean stop of their own: rollout, eval).
void remove_partial_outputs_on_stop_signals();

// Free bytes for an unprivileged writer on the filesystem holding `path`
// (or its nearest existing parent); max() if unknown.
uint64_t free_bytes_at(const std::string& path);

// Shortest text that reads back as the same double (std::to_chars).
void append_number(std::string& out, double value);

}  // namespace recoil
