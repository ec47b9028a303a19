// Running other programs as child processes that a Ctrl-C or a SIGTERM stops
// cleanly (the steps of a sweep job, gnuplot for the figures), and a lock
// per job folder.
//
// Each child runs in its own process group, so a signal reaches the whole
// command (not just the sweep), and it receives kParentEndedSignal (SIGHUP)
// if the sweep dies (PR_SET_PDEATHSIG), so no training is left orphaned. The
// sweep passes a SIGINT/SIGTERM on to every running child as SIGHUP and stops
// starting new ones.
//
// Why not SIGTERM on the sweep's death: the kernel sends the parent-death
// signal each time it moves the child to another parent, and a dying sweep
// passes its children from thread to thread as its threads exit. A training
// took the second SIGTERM for "Ctrl-C again, abort" and died while writing
// its checkpoint. SIGHUP means only "stop cleanly", however often it comes.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <atomic>
#include <optional>
#include <string>
#include <vector>

namespace recoil {

// The exit code of a command stopped by SIGINT/SIGTERM that left its work
// resumable (a training with its checkpoint, a sweep with its job folders).
inline constexpr int kExitInterrupted = 4;

// What a sweep's child receives when the sweep ends without stopping it (killed).
inline constexpr int kParentEndedSignal = SIGHUP;

// An exclusive lock on DIR/lock (flock), held while this object lives and by
// the child processes started with it. The file holds the holder's pid.
class FolderLock {
 public:
  // The lock, or nullopt if another process holds it (its pid in *holder).
  static std::optional<FolderLock> try_acquire(const std::string& dir, pid_t* holder = nullptr);
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&&) = delete;
  ~FolderLock();
  int fd() const { return fd_; }

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

struct ChildResult {
  int exit_code = -1;  // when it exited
  int signal = 0;      // when a signal ended it
  bool ok() const { return signal == 0 && exit_code == 0; }
  // Stopped by a stop this process forwarded (forward_stop_signals_to_children):
  // exit kExitInterrupted, or ended by a stop signal after stop_requested().
  bool stopped_on_request() const;
  std::string describe() const;  // "exit 1", "killed by SIGKILL"
};

// Installs SIGINT/SIGTERM handlers that set stop_requested(), write `message`
// (a static string) to stderr and send every running child's process group
// kParentEndedSignal, which asks for a clean stop however often it comes (a
// scancel reaches the children directly too). A second signal sends SIGKILL:
// the children then stop at once instead of at their next checkpoint.
void forward_stop_signals_to_children(const char* message);
bool stop_requested();

// For a command that stops cleanly itself (a training, after its epoch):
// installs SIGINT/SIGTERM handlers whose first signal sets the returned flag
// and writes `message` (a static string) to stderr; the handlers reset
// (SA_RESETHAND), so a second signal ends the process at once. SIGHUP
// (kParentEndedSignal: the sweep, or the terminal, is gone) sets the flag
// too, however often it comes.
const std::atomic<bool>& stop_at_next_checkpoint_on_signals(const char* message);

// Runs argv[0] with argv in its own process group, stdin from /dev/null and
// stdout and stderr appended to `log_path`; `inherit_fd` (if >= 0, e.g. a
// FolderLock) stays open in the child. Waits for it. Throws std::runtime_error
// if it cannot be started.
ChildResult run_child(const std::vector<std::string>& argv, const std::string& log_path, int inherit_fd = -1);

// The file a shell would run for `program` (a name looked up in $PATH, or a
// path with a '/' as it is): an executable regular file; "" when there is none.
std::string find_on_path(const std::string& program);

}  // namespace recoil
