#include "recoil/core/thread_pool.hpp"

namespace recoil {

uint32_t resolve_thread_count(uint32_t requested) {
  if (requested > 0) return requested;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? cores : 1;
}

ThreadPool::ThreadPool(uint32_t thread_count) : errors_(thread_count > 0 ? thread_count : 1) {
  for (uint32_t i = 1; i < thread_count; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (auto& worker : workers_) worker.join();
}

void ThreadPool::worker_loop(uint32_t index) {
  uint64_t seen = 0;
  while (true) {
    const std::function<void(uint32_t)>* task;
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      task = task_;
    }
    try {
      (*task)(index);
    } catch (...) {
      errors_[index] = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void ThreadPool::run(const std::function<void(uint32_t)>& task) {
  for (auto& e : errors_) e = nullptr;
  {
    std::lock_guard lock(mutex_);
    task_ = &task;
    pending_ = static_cast<uint32_t>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  try {
    task(0);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  for (auto& e : errors_)
    if (e) std::rethrow_exception(e);
}

}  // namespace recoil
