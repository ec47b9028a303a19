#include "recoil/pipeline/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <stdexcept>

namespace recoil {

namespace {

// Process groups of the running children; 0 = free slot. Read by the signal handler.
constexpr int kMaxChildren = 256;
std::atomic<pid_t> child_groups[kMaxChildren];
std::atomic<bool> stop_flag{false};
const char* stop_message = "";

// The first stop reaches the children as kParentEndedSignal ("stop cleanly",
// however often it comes): a signal sent to every process at once (scancel,
// a cgroup kill) also reaches each child directly, and a second SIGTERM of
// its own would end it mid-checkpoint. A second stop here is the user's
// "now": SIGKILL, since a child may already have spent its own first SIGTERM.
extern "C" void on_stop_signal(int) {
  const bool first = !stop_flag.exchange(true);
  if (first) {
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, stop_message, std::strlen(stop_message));
  }
  for (auto& group : child_groups)
    if (const pid_t g = group.load(); g > 0) ::kill(-g, first ? kParentEndedSignal : SIGKILL);
}

std::atomic<bool> checkpoint_stop_flag{false};
const char* checkpoint_stop_message = "";
const char* parent_ended_message = "";

// Async-signal-safe: an atomic store and write(2).
extern "C" void on_checkpoint_stop_signal(int) {
  checkpoint_stop_flag.store(true);
  [[maybe_unused]] const ssize_t n =
      ::write(STDERR_FILENO, checkpoint_stop_message, std::strlen(checkpoint_stop_message));
}

// kParentEndedSignal: the sweep that started us ended. It may come several
// times (once per thread of the sweep that the kernel moves us to as they
// exit), so every one only asks for the stop, and only the first says so.
extern "C" void on_parent_ended_signal(int) {
  if (!checkpoint_stop_flag.exchange(true)) {
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, parent_ended_message, std::strlen(parent_ended_message));
  }
}

int claim_slot(pid_t group) {
  for (int i = 0; i < kMaxChildren; ++i) {
    pid_t expected = 0;
    if (child_groups[i].compare_exchange_strong(expected, group)) return i;
  }
  return -1;
}

std::string signal_name(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

}  // namespace

std::optional<FolderLock> FolderLock::try_acquire(const std::string& dir, pid_t* holder) {
  const std::string path = dir + "/lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot open the lock file: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (holder) {
      char text[32] = {};
      const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
      *holder = n > 0 ? static_cast<pid_t>(std::atol(text)) : 0;
    }
    ::close(fd);
    return std::nullopt;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // The pid is for messages only; the lock itself holds.
  }
  return FolderLock(fd);
}

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock once the children have exited too
}

bool ChildResult::stopped_on_request() const {
  if (exit_code == kExitInterrupted) return true;
  const bool stop_signal = signal == SIGINT || signal == SIGTERM || signal == kParentEndedSignal || signal == SIGKILL;
  return stop_signal && stop_requested();
}

std::string ChildResult::describe() const {
  return signal ? "killed by " + signal_name(signal) : "exit " + std::to_string(exit_code);
}

namespace {
void handle(std::initializer_list<int> signals, void (*handler)(int), int flags) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = flags;
  for (int signal : signals) sigaction(signal, &action, nullptr);
}
}  // namespace

void forward_stop_signals_to_children(const char* message) {
  stop_message = message;
  handle({SIGINT, SIGTERM}, on_stop_signal, SA_RESTART);
}

bool stop_requested() { return stop_flag.load(); }

const std::atomic<bool>& stop_at_next_checkpoint_on_signals(const char* message) {
  checkpoint_stop_message = message;
  handle({SIGINT, SIGTERM}, on_checkpoint_stop_signal, SA_RESETHAND);
  parent_ended_message = "\nrecoil train: SIGHUP (the sweep or population that started this training stops or "
                         "ended, or the terminal closed): stopping after this epoch and writing a checkpoint\n";
  handle({kParentEndedSignal}, on_parent_ended_signal, SA_RESTART);
  return checkpoint_stop_flag;
}

std::string find_on_path(const std::string& program) {
  const auto runnable = [](const std::string& path) {
    struct stat info {};
    return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(path.c_str(), X_OK) == 0;
  };
  if (program.empty()) return "";
  if (program.find('/') != std::string::npos) return runnable(program) ? program : "";
  const char* path = std::getenv("PATH");
  const std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  for (size_t start = 0;;) {
    const size_t colon = dirs.find(':', start);
    const std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;  // an empty entry is the current folder
    if (runnable(candidate)) return candidate;
    if (colon == std::string::npos) return "";
    start = colon + 1;
  }
}

ChildResult run_child(const std::vector<std::string>& argv, const std::string& log_path, int inherit_fd) {
  if (argv.empty()) throw std::invalid_argument("run_child: no command");
  // Everything the child needs is prepared before fork(): after it, in a
  // threaded process, only async-signal-safe calls are allowed.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error(log_path + ": cannot write: " + std::strerror(errno));
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("cannot start ") + argv[0] + ": " + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, kParentEndedSignal);
    if (::getppid() != parent) ::_exit(127);  // the sweep died before prctl
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    if (inherit_fd >= 0) ::fcntl(inherit_fd, F_SETFD, 0);
    ::execv(args[0], args.data());
    static const char message[] = "recoil: cannot execute the job's command\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  ::setpgid(pid, pid);  // also here: whichever of parent and child runs first
  const int slot = claim_slot(pid);
  if (stop_flag.load()) ::kill(-pid, kParentEndedSignal);  // a stop that came before the slot was claimed

  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (slot >= 0) child_groups[slot].store(0);
  ChildResult result;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

}  // namespace recoil
