// Monitor latency per window update (one core, hidden 256, context "all") at d = 256 and 4096,
// the paper-scale training run (210 episodes, d = 256, 130 windows, hidden 256, 300 epochs),
// and one training step with the presets' causal context of 16 windows.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "detector/monitor.h"
#include "detector/synthetic.h"
#include "nn/threads.h"

namespace fdb::detector {
namespace {

std::vector<const core::Episode*> Ptrs(const std::vector<core::Episode>& eps) {
  std::vector<const core::Episode*> out;
  for (const auto& e : eps) out.push_back(&e);
  return out;
}

void BM_MonitorStep(benchmark::State& state) {
  const int d = int(state.range(0));
  nn::SetThreads(1);
  SyntheticOptions o;
  o.episodes = 4;
  o.dim = d;
  o.min_steps = o.max_steps = 8;
  auto data = MakeSyntheticEpisodes(o);
  data[0].success = true;
  data[1].success = false;
  HnsConfig c;
  c.context = 0;
  c.hidden = 256;
  c.window = 1;  // every step completes a window: each Step is one window update
  c.epochs = 0;  // initialised weights: the latency does not depend on their values
  HideAndSeek det(c);
  FitOptions fo;
  fo.window = 1;
  det.Fit(Ptrs(data), fo);
  MonitorOptions mo;
  mo.max_windows = 1 << 20;
  Monitor mon(det, FixedBand(2.f), mo);
  core::MatrixF x = core::MatrixF::Random(64, d);
  int t = 0;
  for (auto _ : state) {
    auto out = mon.Step({x.row(t & 63).data(), size_t(d)});
    benchmark::DoNotOptimize(out);
    if (++t == (1 << 20)) mon.Reset(), t = 0;
  }
}
BENCHMARK(BM_MonitorStep)->Arg(256)->Arg(4096)->Unit(benchmark::kMicrosecond);

void BM_PaperScaleTraining(benchmark::State& state) {
  SyntheticOptions o;
  o.episodes = 210;
  o.dim = 256;
  o.min_steps = o.max_steps = 130;
  o.failure_rate = 0.4;
  auto data = MakeSyntheticEpisodes(o);
  HnsConfig c;
  c.context = 0;
  c.hidden = 256;
  c.window = 1;  // 130 steps -> 130 windows
  c.epochs = int(state.range(1));
  FitOptions fo;
  fo.window = 1;
  fo.threads = int(state.range(0));
  double seconds = 0, flops = 0;
  for (auto _ : state) {
    HideAndSeek det(c);
    det.Fit(Ptrs(data), fo);
    seconds = det.stats().seconds;
    flops = det.stats().flops;
  }
  state.counters["train_s"] = seconds;
  state.counters["GFLOP/s"] = flops / seconds / 1e9;
  state.counters["epochs"] = c.epochs;
}
// {threads, epochs}: the full run, and a 10-epoch slice for quick checks
BENCHMARK(BM_PaperScaleTraining)->Args({2, 300})->Args({2, 10})->Args({1, 10})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// One training step (a balanced batch of 64 episodes of 65-130 windows, hidden 256) with
// context 16: every window is scored from its own 16-window LSTM context, up to 8,320 sequences
// of 16 steps (the batch is padded to the largest size seen, so that its matrices keep their
// memory from step to step).
// {input dim, threads, warmup}: warmup 0 = L_inter + L_intra from the first step (as after the
// paper's 50 warmup epochs), 1 = L_inter alone (the warmup epochs). Time per step, achieved
// GFLOP/s of the GEMM work done, and the share of sequences the backward pass ran over.
// step_s is the median over the steps after the first (which also allocates the activations,
// about 2 GB at d = 256, and takes several times longer); first_step_s is that first one.
void BM_ContextTrainStep(benchmark::State& state) {
  SyntheticOptions o;
  o.episodes = 64;
  o.dim = int(state.range(0));
  o.min_steps = 65;  // episodes of 65-130 windows, as real data
  o.max_steps = 130;
  auto data = MakeSyntheticEpisodes(o);
  HnsConfig c;
  c.context = 16;
  c.hidden = 256;
  c.window = 1;
  c.epochs = 14;  // one batch per epoch (64 episodes); the batch sizes settle in the first few
  c.warmup_epochs = state.range(2) ? c.epochs : 0;
  FitOptions fo;
  fo.window = 1;
  fo.threads = int(state.range(1));
  fo.quiet = true;
  double seconds = 0, flops = 0, kept = 0, first = 0, median = 0;
  for (auto _ : state) {
    HideAndSeek det(c);
    det.Fit(Ptrs(data), fo);
    seconds = det.stats().seconds;
    flops = det.stats().flops;
    kept = double(det.stats().sequences_backward) / double(std::max<int64_t>(1, det.stats().sequences));
    std::vector<double> steps = det.stats().epoch_seconds;
    first = steps.front();
    steps.erase(steps.begin());
    std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
    median = steps[steps.size() / 2];
  }
  state.counters["step_s"] = median;
  state.counters["first_step_s"] = first;
  state.counters["GFLOP/s"] = flops / c.epochs / median / 1e9;  // at the median step
  state.counters["fit_s"] = seconds;
  state.counters["backward_share"] = kept;
}
BENCHMARK(BM_ContextTrainStep)
    ->Args({256, 2, 0})
    ->Args({256, 2, 1})
    ->Args({4096, 2, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace fdb::detector

BENCHMARK_MAIN();
