// Monitor soak (issue 21; docs/reliability.md): N steps (default 10,000,000) through one
// Monitor. It checks two things:
// - no allocation inside Monitor::Step after construction (global operator new is counted
//   here);
// - scores equal to the offline scorer's at checkpoints along the way (no drift in the ring
//   buffers). With a context of k windows, window i's score depends only on windows
//   i-k+1..i, so the offline answer is HideAndSeek::ScoreWindows over the last k pooled
//   windows.
// Exits non-zero on any allocation or a score off by more than 1e-5.
//   build/benchmarks/detector/monitor_soak [--steps N] [--every M]
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <new>
#include <string>
#include <vector>

#include "core/random.h"
#include "detector/conformal.h"
#include "detector/hide_and_seek.h"
#include "detector/monitor.h"
#include "detector/synthetic.h"

namespace {
std::atomic<long long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

int main(int argc, char** argv) {
  using namespace fdb;
  long long steps = 10'000'000, every = 1'000'000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--steps") steps = std::atoll(argv[i + 1]);
    else if (a == "--every") every = std::atoll(argv[i + 1]);
    else {
      std::fprintf(stderr, "monitor_soak: unknown option %s (--steps N, --every M)\n", a.c_str());
      return 2;
    }
  }
  if (steps < 1 || every < 1) {
    std::fprintf(stderr, "monitor_soak: --steps and --every must be >= 1\n");
    return 2;
  }
  const int d = 32, w = 4, k = 16;
  detector::SyntheticOptions so;
  so.episodes = 16;
  so.dim = d;
  const auto eps = detector::MakeSyntheticEpisodes(so);
  std::vector<const core::Episode*> train;
  for (const auto& e : eps) train.push_back(&e);
  detector::HnsConfig c;  // the paper's LSTM with a 16-window context, small and quickly fitted
  c.hidden = 64;
  c.context = k;
  c.epochs = 2;
  c.warmup_epochs = 1;
  c.batch_size = 8;
  detector::HideAndSeek h(c);
  detector::FitOptions fo;
  fo.window = w;
  h.Fit(train, fo);
  detector::Monitor mon(h, detector::FixedBand(0.5f));

  core::Rng rng(2026, "soak");
  std::vector<float> x(d), pooled(d, 0.f);
  std::deque<std::vector<float>> last;  // the last k pooled windows (raw, as ScoreWindows takes them)
  long long in_step = 0, checks = 0, windows = 0;
  double worst = 0, seconds = 0;
  for (long long t = 0; t < steps; ++t) {
    // a slow random walk per dimension with noise, bounded
    for (int j = 0; j < d; ++j) x[j] = float(std::sin(1e-5 * double(t) * (j + 1)) + 0.3 * rng.Normal());
    for (int j = 0; j < d; ++j) pooled[j] += x[j] / float(w);
    const long long before = g_allocations.load(std::memory_order_relaxed);
    const auto t0 = std::chrono::steady_clock::now();
    const detector::MonitorOutput o = mon.Step(x);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    in_step += g_allocations.load(std::memory_order_relaxed) - before;
    if (!o.updated) continue;
    ++windows;
    last.push_back(pooled);
    if (int(last.size()) > k) last.pop_front();
    std::fill(pooled.begin(), pooled.end(), 0.f);
    if ((t + 1) % every < w && int(last.size()) == k) {
      core::MatrixF m(k, d);
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < d; ++j) m(i, j) = last[size_t(i)][size_t(j)];
      const float offline = h.ScoreWindows(m).back();
      worst = std::max(worst, double(std::abs(offline - o.score)));
      ++checks;
      std::printf("step %lld  window %d  monitor %.6f  offline %.6f\n", t + 1, o.window_index, o.score, offline);
    }
  }
  std::printf("monitor_soak: %lld steps, %lld windows, %.3f us per step, %lld allocations inside Step, "
              "%lld checkpoints, largest |monitor - offline| %.2e\n",
              steps, windows, 1e6 * seconds / double(steps), in_step, checks, worst);
  return in_step == 0 && worst <= 1e-5 && checks > 0 ? 0 : 1;
}
