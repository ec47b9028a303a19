// A fixed set of worker threads that run one task per thread and wait for all
// (fork-join once per policy step). The calling thread runs task 0 itself.
//
// A fork-join of small work (1024 environments step in ~0.5 ms) is dominated
// by waking sleeping threads, so both sides spin for a short while (about
// kSpinIterations pause instructions, ~10-50 microseconds) before they sleep
// on the atomic (a futex): back-to-back steps then never reach the kernel,
// while a pool left idle costs no CPU.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace recoil {

class ThreadPool {
 public:
  explicit ThreadPool(uint32_t thread_count);  // including the caller
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  uint32_t size() const { return static_cast<uint32_t>(workers_.size() + 1); }
  // Runs task(i) for i in [0, size()) concurrently; rethrows the exception of
  // the lowest-numbered task that threw, after every task has finished.
  // Allocates nothing.
  void run(const std::function<void(uint32_t)>& task);

  static constexpr uint32_t kSpinIterations = 2048;

 private:
  void worker_loop(uint32_t index);

  std::vector<std::thread> workers_;
  const std::function<void(uint32_t)>* task_ = nullptr;  // published by generation_ (release)
  // 32 bits: what a futex waits on directly. Bumped once per run() (and to stop).
  std::atomic<uint32_t> generation_{0};
  std::atomic<bool> stopping_{false};
  std::atomic<uint32_t> pending_{0};                     // workers still running this generation's task
  std::vector<std::exception_ptr> errors_;
};

// 0 → the number of cores.
uint32_t resolve_thread_count(uint32_t requested);

}  // namespace recoil
