// A fixed-size thread pool with a parallel-for; jobs = 1 runs inline on the caller.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <queue>
#include <thread>
#include <vector>

namespace fdb::core {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // threads <= 1: no worker threads, work runs inline
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }
  // Calls fn(i, worker) for i in [0, n); worker in [0, size()) identifies the calling worker
  // so that callers can keep per-worker state (one mjData per worker). Blocks until all are
  // done; the first exception thrown by fn is rethrown here after the others finish.
  void ParallelFor(size_t n, const std::function<void(size_t i, int worker)>& fn);

 private:
  void WorkerLoop(int worker);
  void DrainLocked(std::unique_lock<std::mutex>& lock, int worker);  // mu_ held on entry/exit
  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_, done_cv_;
  const std::function<void(size_t, int)>* fn_ = nullptr;
  size_t next_ = 0, total_ = 0, finished_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

int HardwareThreads();  // std::thread::hardware_concurrency, at least 1

}  // namespace fdb::core
