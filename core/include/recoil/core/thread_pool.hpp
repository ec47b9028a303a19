// A fixed set of worker threads that run one task per thread and wait for all
// (fork-join once per policy step). The calling thread runs task 0 itself.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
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
  void run(const std::function<void(uint32_t)>& task);

 private:
  void worker_loop(uint32_t index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  const std::function<void(uint32_t)>* task_ = nullptr;
  uint64_t generation_ = 0;
  uint32_t pending_ = 0;
  bool stopping_ = false;
  std::vector<std::exception_ptr> errors_;
};

// 0 → the number of cores.
uint32_t resolve_thread_count(uint32_t requested);

}  // namespace recoil
