// Threads used by Eigen's matrix products (through OpenMP when the build has it), and the
// column-chunked loops that spread element-wise work over the same threads.
#pragma once

#include <algorithm>
#include <cstdint>

namespace fdb::nn {

// Sets the number of threads of Eigen's GEMMs (1 = serial); returns the previous value.
int SetThreads(int threads);
int Threads();

// Sets the thread count for a scope and restores the previous one when it ends.
class ScopedThreads {
 public:
  explicit ScopedThreads(int threads) : previous_(SetThreads(threads)) {}
  ~ScopedThreads() { SetThreads(previous_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int previous_;
};

// f(first, count) over [0, n) in chunks of a fixed size, the chunks spread over Threads().
// Chunk boundaries do not depend on the thread count, so element-wise work done this way gives
// the same bits on any number of threads. Do not call Eigen products inside f.
template <typename F>
void ForColumnChunks(int64_t n, F&& f) {
  constexpr int64_t kChunk = 512;
  const int64_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) num_threads(Threads()) if (chunks > 1)
  for (int64_t k = 0; k < chunks; ++k) f(k * kChunk, std::min(kChunk, n - k * kChunk));
}

}  // namespace fdb::nn
