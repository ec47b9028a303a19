#include "recoil/core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace recoil {

std::string read_input_file(const std::string& path, const std::string& what, size_t max_bytes) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) throw std::runtime_error(path + ": cannot open " + what + ": no such file");
    throw std::runtime_error(path + ": cannot open " + what + ": " + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw std::runtime_error(path + ": is a folder, not a " + what);
  if (!S_ISREG(info.st_mode) && !S_ISFIFO(info.st_mode))
    throw std::runtime_error(path + ": is a device or socket, not a " + what + " (a regular file)");
  if (S_ISREG(info.st_mode) && static_cast<unsigned long long>(info.st_size) > max_bytes)
    throw std::runtime_error(path + ": " + std::to_string(info.st_size) + " bytes: too large for a " + what +
                             " (at most " + std::to_string(max_bytes) + ")");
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
    if (bytes.size() > max_bytes) {  // a pipe that does not end
      ::close(fd);
      throw std::runtime_error(path + ": more than " + std::to_string(max_bytes) + " bytes: too large for a " + what);
    }
  }
  ::close(fd);
  if (bytes.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::runtime_error(path + ": empty " + what);
  return bytes;
}

}  // namespace recoil
