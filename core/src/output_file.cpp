#include "recoil/core/output_file.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace recoil {

OutputFile::OutputFile(std::string path)
    : path_(std::move(path)), temporary_path_(path_ + ".partial." + std::to_string(::getpid())) {
  stream_.open(temporary_path_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw std::runtime_error(path_ + ": cannot write");
}

OutputFile::~OutputFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_path_, ec);
  }
}

void OutputFile::commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok) throw std::runtime_error(path_ + ": write failed");
  std::filesystem::rename(temporary_path_, path_);
  committed_ = true;
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

}  // namespace recoil
