#include "core/thread_pool.h"

#include <algorithm>

#include "core/error.h"

namespace fdb::core {

// The calling thread takes part as worker 0, so `threads` threads do the work and
// threads - 1 of them are background workers.
ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)) {
  workers_.reserve(static_cast<size_t>(threads_ - 1));
  for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::ParallelFor(size_t n, const std::function<void(size_t i, int worker)>& fn) {
  if (n == 0) return;
  if (workers_.empty()) {
    for (size_t i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  std::unique_lock<std::mutex> lock(mu_);
  // one ParallelFor at a time: a nested or concurrent call would overwrite the running one
  FDB_CHECK_MSG(fn_ == nullptr, "ThreadPool::ParallelFor is not reentrant");
  fn_ = &fn;
  next_ = 0;
  total_ = n;
  finished_ = 0;
  error_ = nullptr;
  ++generation_;
  cv_.notify_all();

  // the caller works too, as worker 0
  DrainLocked(lock, 0);
  done_cv_.wait(lock, [this] { return finished_ == total_; });
  fn_ = nullptr;
  std::exception_ptr err = error_;
  error_ = nullptr;
  lock.unlock();
  if (err) std::rethrow_exception(err);
}

void ThreadPool::WorkerLoop(int worker) {
  std::unique_lock<std::mutex> lock(mu_);
  uint64_t seen = 0;
  while (true) {
    cv_.wait(lock, [&] { return stop_ || (generation_ != seen && next_ < total_); });
    if (stop_) return;
    seen = generation_;
    DrainLocked(lock, worker);
  }
}

// Runs indices until none are left. Indices are handed out one at a time, so slow items do
// not hold up the others; the first exception stops the hand-out and is kept for the caller.
void ThreadPool::DrainLocked(std::unique_lock<std::mutex>& lock, int worker) {
  while (next_ < total_) {
    const size_t i = next_++;
    const auto* fn = fn_;
    lock.unlock();
    std::exception_ptr err;
    try {
      (*fn)(i, worker);
    } catch (...) {
      err = std::current_exception();
    }
    lock.lock();
    ++finished_;
    if (err && !error_) {
      error_ = err;
      finished_ += total_ - next_;  // the indices never handed out count as finished
      next_ = total_;
    }
    if (finished_ == total_) done_cv_.notify_all();
  }
}

int HardwareThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

}  // namespace fdb::core
