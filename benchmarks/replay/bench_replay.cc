// Loading a real-rollout dataset at paper scale: 500 episodes x 520 steps x 4096 dims (about
// 4.3 GB of float32 embeddings). The claim (issue 7): the load runs at the speed of reading the
// files, with no per-element parsing, in at most 1.5x the data's size in memory.
//
// The benchmark writes a synthetic dataset of that shape into a temporary folder (removed at
// exit), then compares, each in a forked child so that its peak RSS (wait4's ru_maxrss) is its
// own:
//   BM_RawRead      a `cat`-style sequential read of every .npy file into a 4 MiB buffer
//   BM_LoadReplay   policies::LoadReplay (validating, into the episodes' own matrices)
//   BM_MapReplay    policies::MapReplay (validating, the arrays memory-mapped in place)
//   BM_CoreLoadAll  core::LoadAllEpisodes, for reference
// with the page cache warm (the files were just read) and cold (each file's pages dropped with
// fdatasync + posix_fadvise(DONTNEED), which needs no root).
//
// Environment: FDB_REPLAY_BENCH_SHAPE="episodes,steps,dims" (default "500,520,4096"; e.g.
// "50,520,4096" for a quick run), FDB_REPLAY_BENCH_DIR (default: the system temp dir).
// Counters: GB/s of array data, data_GB, peak_rss_over_data (peak RSS of the child / data bytes)
// and rss_growth_over_data (the same minus the child's RSS before loading).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/thread_pool.h"
#include "policies/replay/replay.h"

namespace fdb::policies {
namespace {

namespace fs = std::filesystem;

struct Shape {
  int episodes = 500, steps = 520, dims = 4096;
};
constexpr int kActionDim = 7;

Shape ShapeFromEnv() {
  Shape s;
  if (const char* env = std::getenv("FDB_REPLAY_BENCH_SHAPE")) {
    if (std::sscanf(env, "%d,%d,%d", &s.episodes, &s.steps, &s.dims) != 3 || s.episodes < 2 ||
        s.steps < 1 || s.dims < 1) {
      std::fprintf(stderr, "FDB_REPLAY_BENCH_SHAPE must be \"episodes,steps,dims\", got %s\n", env);
      std::exit(2);
    }
  }
  return s;
}

struct Fixture {
  std::string dir;
  std::vector<std::string> files;  // every .npy of the dataset
  uint64_t data_bytes = 0;         // array data, without headers
};
Fixture* g_fixture = nullptr;

// writes the synthetic dataset; two tasks so that it looks like a real one to the loader
void WriteDataset(Fixture& fx, const Shape& shape) {
  core::DatasetInfo info;
  info.suite = "bench";
  info.policy = "replay";
  info.embed_dim = shape.dims;
  info.action_dim = kActionDim;
  info.tasks = {{0, "a", "task a"}, {1, "b", "task b"}};
  core::DatasetWriter writer(fx.dir, info);
  core::ThreadPool pool(core::HardwareThreads());
  pool.ParallelFor(static_cast<size_t>(shape.episodes), [&](size_t i, int) {
    core::Episode e;
    e.id = static_cast<int>(i);
    e.task = static_cast<int>(i % 2);
    e.success = i % 3 != 0;
    e.length = shape.steps;
    e.embeddings.resize(shape.steps, shape.dims);
    float* p = e.embeddings.data();
    for (int64_t k = 0; k < e.embeddings.size(); ++k)
      p[k] = static_cast<float>((k + i) % 977) * 1e-3f;
    e.actions = core::MatrixF::Constant(shape.steps, kActionDim, 0.25f);
    writer.Write(e);
  });
  for (const auto& m : writer.episodes()) {
    for (const char* name : {"embeddings.npy", "actions.npy"}) {
      fx.files.push_back((fs::path(fx.dir) / m.dir / name).string());
    }
  }
  fx.data_bytes =
      static_cast<uint64_t>(shape.episodes) * shape.steps * (shape.dims + kActionDim) * 4;
}

// drops the files' pages from the page cache (flushed first: dirty pages cannot be dropped)
void DropCache(const Fixture& fx) {
  for (const auto& f : fx.files) {
    const int fd = ::open(f.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    ::fdatasync(fd);
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    ::close(fd);
  }
}

// resident set size of this process now, in bytes
uint64_t CurrentRss() {
  std::ifstream in("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  in >> size >> resident;
  return resident * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
}

void RawRead(const Fixture& fx) {
  std::vector<char> buf(size_t{4} << 20);
  uint64_t total = 0;
  for (const auto& f : fx.files) {
    const int fd = ::open(f.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) std::abort();
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);
    ssize_t n;
    while ((n = ::read(fd, buf.data(), buf.size())) > 0) total += static_cast<uint64_t>(n);
    ::close(fd);
  }
  benchmark::DoNotOptimize(total);
}

enum Method { kRaw, kReplay, kMapped, kCore };

struct ChildResult {
  double seconds = 0;
  uint64_t rss_before = 0;
  uint64_t loaded_bytes = 0;
};

// runs one load in a forked child; returns its timing and its peak RSS (bytes)
ChildResult RunInChild(Method method, int threads, uint64_t* peak_rss) {
  int fds[2];
  if (::pipe(fds) != 0) std::abort();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ChildResult r;
    r.rss_before = CurrentRss();
    const auto t0 = std::chrono::steady_clock::now();
    if (method == kRaw) {
      RawRead(*g_fixture);
      r.loaded_bytes = g_fixture->data_bytes;
    } else if (method == kReplay) {
      ReplayData data = LoadReplay(g_fixture->dir, {.threads = threads});
      r.loaded_bytes = data.ArrayBytes();
    } else if (method == kMapped) {
      const MappedReplay data = MapReplay(g_fixture->dir, {.threads = threads});
      for (const auto& e : data.episodes) {
        r.loaded_bytes +=
            4 * static_cast<uint64_t>(e.embeddings.Matrix().size() + e.actions.Matrix().size());
      }
    } else {
      const core::Dataset ds = core::OpenDataset(g_fixture->dir);
      const std::vector<core::Episode> eps = core::LoadAllEpisodes(ds);
      for (const auto& e : eps) r.loaded_bytes += 4 * (e.embeddings.size() + e.actions.size());
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (::write(fds[1], &r, sizeof(r)) != sizeof(r)) ::_exit(3);
    ::_exit(0);  // skip freeing gigabytes
  }
  ::close(fds[1]);
  ChildResult r;
  const bool got = ::read(fds[0], &r, sizeof(r)) == sizeof(r);
  ::close(fds[0]);
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_replay: the child failed\n");
    std::exit(1);
  }
  *peak_rss = static_cast<uint64_t>(ru.ru_maxrss) * 1024;  // ru_maxrss is in KiB
  return r;
}

void BM_Load(benchmark::State& state, Method method) {
  const int threads = static_cast<int>(state.range(0));
  const bool cold = state.range(1) != 0;
  uint64_t peak = 0, growth = 0;
  ChildResult last;
  for (auto _ : state) {
    if (cold) DropCache(*g_fixture);
    uint64_t p = 0;
    last = RunInChild(method, threads, &p);
    state.SetIterationTime(last.seconds);
    peak = std::max(peak, p);
    growth = std::max(growth, p - std::min(p, last.rss_before));
  }
  if (last.loaded_bytes != g_fixture->data_bytes) {
    state.SkipWithError("loaded a different number of bytes than the dataset holds");
  }
  const double data = static_cast<double>(g_fixture->data_bytes);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_fixture->data_bytes));
  state.counters["data_GB"] = data / 1e9;
  state.counters["peak_rss_over_data"] = static_cast<double>(peak) / data;
  state.counters["rss_growth_over_data"] = static_cast<double>(growth) / data;
  state.SetLabel(cold ? "cold cache" : "warm cache");
}

void Args(benchmark::internal::Benchmark* b, bool threaded) {
  for (int cold : {0, 1}) {
    b->Args({1, cold});
    if (threaded && core::HardwareThreads() > 1) b->Args({core::HardwareThreads(), cold});
  }
  b->ArgNames({"threads", "cold"})->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
}

BENCHMARK_CAPTURE(BM_Load, RawRead, kRaw)->Apply([](auto* b) { Args(b, false); });
BENCHMARK_CAPTURE(BM_Load, LoadReplay, kReplay)->Apply([](auto* b) { Args(b, true); });
BENCHMARK_CAPTURE(BM_Load, MapReplay, kMapped)->Apply([](auto* b) { Args(b, true); });
BENCHMARK_CAPTURE(BM_Load, CoreLoadAll, kCore)->Apply([](auto* b) { Args(b, false); });

}  // namespace
}  // namespace fdb::policies

int main(int argc, char** argv) {
  using namespace fdb::policies;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const Shape shape = ShapeFromEnv();
  const char* base = std::getenv("FDB_REPLAY_BENCH_DIR");
  std::string tmpl =
      (fs::path(base ? base : fs::temp_directory_path().string()) / "fdb_bench_replay_XXXXXX")
          .string();
  if (!::mkdtemp(tmpl.data())) {
    std::perror("mkdtemp");
    return 1;
  }
  Fixture fx;
  fx.dir = tmpl + "/ds";
  std::fprintf(stderr, "bench_replay: writing %d x %d x %d to %s ...\n", shape.episodes,
               shape.steps, shape.dims, fx.dir.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  WriteDataset(fx, shape);
  std::fprintf(stderr, "bench_replay: wrote %.2f GB of array data in %.1f s\n",
               static_cast<double>(fx.data_bytes) / 1e9,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  g_fixture = &fx;
  benchmark::AddCustomContext("shape", std::to_string(shape.episodes) + "x" +
                                           std::to_string(shape.steps) + "x" +
                                           std::to_string(shape.dims));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(tmpl, ec);
  return 0;
}
