#include "recoil/core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace recoil {

void check_input_file(const std::string& path, const std::string& what, uint64_t max_bytes) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) throw std::runtime_error(path + ": cannot open " + what + ": no such file");
    throw std::runtime_error(path + ": cannot open " + what + ": " + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw std::runtime_error(path + ": is a folder, not a " + what);
  // A pipe is refused too: opening one blocks until a writer comes, and it may never end.
  if (!S_ISREG(info.st_mode))
    throw std::runtime_error(path + ": is a device, pipe or socket, not a " + what + " (a regular file)");
  if (static_cast<uint64_t>(info.st_size) > max_bytes)
    throw std::runtime_error(path + ": " + std::to_string(info.st_size) + " bytes: too large for a " + what +
                             " (at most " + std::to_string(max_bytes) + ")");
}

std::string read_input_file(const std::string& path, const std::string& what, uint64_t max_bytes, bool allow_empty) {
  check_input_file(path, what, max_bytes);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open " + what + ": " + std::strerror(errno));
  std::string bytes;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw std::runtime_error(path + ": cannot read " + what + ": " + std::strerror(error));
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<size_t>(n));
    if (bytes.size() > max_bytes) {  // a file that grows while read (or a /proc file, whose size is 0)
      ::close(fd);
      throw std::runtime_error(path + ": more than " + std::to_string(max_bytes) + " bytes: too large for a " + what);
    }
  }
  ::close(fd);
  if (!allow_empty && bytes.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::runtime_error(path + ": empty " + what);
  return bytes;
}

std::ifstream open_input_file(const std::string& path, const std::string& what, uint64_t max_bytes) {
  check_input_file(path, what, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open " + what + ": " + std::strerror(errno));
  return in;
}

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
    cells.push_back(line.substr(start, comma - start));
  if (!line.empty()) cells.push_back(line.substr(start));
  return cells;
}

}  // namespace recoil
