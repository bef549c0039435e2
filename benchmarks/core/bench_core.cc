// Speed of the core pieces that sit on hot paths: .npy reading, stream keys, the pool.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "core/npy.h"
#include "core/random.h"
#include "core/thread_pool.h"

namespace fdb::core {
namespace {

// reading a [rows, 1024] float32 array: one bulk read, so this should run at disk-cache speed
void BM_ReadNpy(benchmark::State& state) {
  const int64_t rows = state.range(0), cols = 1024;
  std::vector<float> data(static_cast<size_t>(rows * cols), 0.5f);
  const std::string path =
      (std::filesystem::temp_directory_path() / "fdb_bench_core_read.npy").string();
  WriteNpyF32(path, {rows, cols}, data.data());
  for (auto _ : state) {
    NpyArray a = ReadNpy(path);
    benchmark::DoNotOptimize(a.f32.data());
  }
  state.SetBytesProcessed(state.iterations() * rows * cols * 4);
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadNpy)->Arg(64)->Arg(4096);

void BM_StreamKey(benchmark::State& state) {
  uint64_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(StreamKey(42, "collect/episode", i++));
}
BENCHMARK(BM_StreamKey);

void BM_Normal(benchmark::State& state) {
  Rng rng(1, "bench");
  for (auto _ : state) benchmark::DoNotOptimize(rng.Normal());
}
BENCHMARK(BM_Normal);

// per-call overhead of an almost empty ParallelFor
void BM_ParallelForOverhead(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  std::vector<int> out(64);
  for (auto _ : state) {
    pool.ParallelFor(out.size(), [&](size_t i, int) { out[i] = static_cast<int>(i); });
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ParallelForOverhead)->Arg(1)->Arg(2);

}  // namespace
}  // namespace fdb::core
