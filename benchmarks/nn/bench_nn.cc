// The machine's float32 GEMM rate through Eigen and through nn::Gemm, and one Hide-and-Seek LSTM
// training step (batch 64, 100 windows, hidden 256) at input 256 and 4096, with achieved GFLOP/s.
#include <benchmark/benchmark.h>

#include "core/random.h"
#include "nn/adamw.h"
#include "nn/dense.h"
#include "nn/gemm.h"
#include "nn/lstm.h"
#include "nn/threads.h"

namespace fdb::nn {
namespace {

void BM_GemmF32(benchmark::State& state) {
  const int n = int(state.range(0));
  SetThreads(int(state.range(1)));
  Mat a = Mat::Random(n, n), b = Mat::Random(n, n), c(n, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * n * n / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GemmF32)->Args({1024, 1})->Args({1024, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// nn::Gemm (nn/gemm.h) on the two large products of the input-4096 LSTM step: the input
// projection Wx X ([1024 x 4096] [4096 x 6400]) and its weight gradient dG X^T
// ([1024 x 6400] [6400 x 4096]), next to Eigen's product on the same operands.
// Args: {0 = projection, 1 = weight gradient; threads; 0 = nn::Gemm, 1 = Eigen}.
void BM_LstmInputGemm(benchmark::State& state) {
  const int64_t H4 = 1024, D = 4096, W = 6400;
  const bool grad = state.range(0) == 1, eigen = state.range(2) == 1;
  SetThreads(int(state.range(1)));
  const Mat w = Mat::Random(H4, D), x = Mat::Random(D, W), dg = Mat::Random(H4, W);
  Mat out = grad ? Mat::Zero(H4, D) : Mat(H4, W);
  for (auto _ : state) {
    if (grad && eigen) out.noalias() += dg * x.transpose();
    if (grad && !eigen) MatMulAdd(dg, Trans::kNo, x, Trans::kYes, out);
    if (!grad && eigen) out.noalias() = w * x;
    if (!grad && !eigen) MatMul(w, Trans::kNo, x, Trans::kNo, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * H4 * D * W / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LstmInputGemm)->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Args: {input dim, threads}.
void BM_LstmTrainStep(benchmark::State& state) {
  const int D = int(state.range(0)), H = 256, T = 100, B = 64;
  SetThreads(int(state.range(1)));
  Lstm lstm(D, H);
  Dense head(H, 1, Activation::kSigmoid);
  ParamLayout layout;
  lstm.Register(layout);
  head.Register(layout, "head");
  FloatVector p(size_t(layout.size())), g(p.size());
  core::Rng rng(1, "bench");
  lstm.Init(p.data(), rng);
  head.Init(p.data(), rng);
  Mat x = Mat::Random(D, T * B), y, s, ds = Mat::Random(1, T * B), dy, scratch;
  SeqCache cache;
  AdamW opt(layout.size(), {});
  for (auto _ : state) {
    lstm.Forward(p.data(), x, T, B, y, cache);
    head.Forward(p.data(), y, s);
    std::fill(g.begin(), g.end(), 0.f);
    head.Backward(p.data(), y, s, ds, g.data(), &dy, scratch);
    lstm.Backward(p.data(), x, dy, T, B, cache, g.data(), nullptr);
    opt.Step(p.data(), g.data());
  }
  // forward Wx x + Wh h, backward dWx, dWh and Wh^T dG (no input gradient)
  const double flops = 2.0 * T * B * (4.0 * H * (D + H) + 4.0 * H * D + 8.0 * H * H);
  state.counters["GFLOP/s"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_LstmTrainStep)->Args({256, 1})->Args({256, 2})->Args({4096, 1})->Args({4096, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace fdb::nn

BENCHMARK_MAIN();
