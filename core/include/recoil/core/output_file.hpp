// A result file written beside its final name and renamed into place only
// when complete, so a failed run never leaves a file that looks like a result.
#pragma once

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

// Shortest text that reads back as the same double (std::to_chars).
void append_number(std::string& out, double value);

}  // namespace recoil
