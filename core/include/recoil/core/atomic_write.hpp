// Writing a whole file so that it is either complete or absent: the bytes go
// to PATH.partial.<pid>, are flushed to disk, and the file is renamed into
// place; on any failure (a full disk, a file-size limit) the temporary file is
// removed, the previous PATH is left as it was, and std::runtime_error says why.
// Header-only and POSIX-only, so the `mlp` plugin's policy-file code can use it.
#pragma once

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace recoil {

// Removes PATH.partial.<pid> files whose writer no longer runs (a process
// killed before it could clean up), so a later successful write leaves none.
inline void remove_stale_partials(const std::string& path) {
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const std::string prefix = (slash == std::string::npos ? path : path.substr(slash + 1)) + ".partial.";
  DIR* folder = ::opendir(dir.c_str());
  if (!folder) return;
  while (const dirent* entry = ::readdir(folder)) {
    const std::string name = entry->d_name;
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // its writer may still be at work
    ::unlink((dir + name).c_str());
  }
  ::closedir(folder);
}

inline void write_file_atomically(const std::string& path, std::string_view bytes) {
  remove_stale_partials(path);
  const std::string temporary = path + ".partial." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(temporary + ": cannot create: " + std::strerror(errno));
  auto fail = [&](const char* what) {
    const int error = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    throw std::runtime_error(path + ": " + what + ": " + std::strerror(error));
  };
  // Past a file-size limit write() fails with EFBIG instead of killing the process.
  const auto previous_xfsz = std::signal(SIGXFSZ, SIG_IGN);
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      std::signal(SIGXFSZ, previous_xfsz);
      if (n == 0) errno = EIO;
      fail("write failed");
    }
    written += static_cast<size_t>(n);
  }
  std::signal(SIGXFSZ, previous_xfsz);
  if (::fsync(fd) != 0) fail("write failed");
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(path + ": write failed: " + std::strerror(error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(path + ": cannot rename into place: " + std::strerror(error));
  }
}

}  // namespace recoil
