// The machine's float32 GEMM rate through Eigen and through nn::Gemm, and one Hide-and-Seek LSTM
// training step (batch 64, 100 windows, hidden 256) at input 256 and 4096, with achieved GFLOP/s.
// BM_GemmShapes puts nn::Gemm, Eigen and (when built with it) OpenBLAS's cblas_sgemm side by side
// on one thread on the shapes in use (docs/gemm.md has the figures); BM_OpenBlasThreadBits says
// whether OpenBLAS's results depend on its thread count.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#if defined(FDB_HAVE_OPENBLAS)
#include <cblas.h>
#endif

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

// The products of nn's users, C [m x n] = op(A) op(B), column-major.
struct GemmShape {
  const char* name;
  int64_t m, n, k;
  Trans ta, tb;
};
const std::vector<GemmShape>& GemmShapes() {
  // conv encoder of 64 images 3 x 64 x 64, im2col: forward W [Cout x K] cols [K x B Ho Wo], weight
  // gradient dY [Cout x B Ho Wo] cols^T [B Ho Wo x K]
  static const std::vector<GemmShape> shapes = {
      {"square_1024", 1024, 1024, 1024, Trans::kNo, Trans::kNo},
      {"lstm_proj", 1024, 6400, 4096, Trans::kNo, Trans::kNo},
      {"lstm_wgrad", 1024, 4096, 6400, Trans::kNo, Trans::kYes},
      {"conv1_fwd", 32, 64 * 32 * 32, 75, Trans::kNo, Trans::kNo},
      {"conv2_fwd", 64, 64 * 16 * 16, 288, Trans::kNo, Trans::kNo},
      {"conv3_fwd", 64, 64 * 16 * 16, 576, Trans::kNo, Trans::kNo},
      {"conv1_wgrad", 32, 75, 64 * 32 * 32, Trans::kNo, Trans::kYes},
      {"conv2_wgrad", 64, 288, 64 * 16 * 16, Trans::kNo, Trans::kYes},
      {"conv3_wgrad", 64, 576, 64 * 16 * 16, Trans::kNo, Trans::kYes},
  };
  return shapes;
}

struct GemmOperands {
  Mat a, b, c;
  explicit GemmOperands(const GemmShape& s)
      : a(s.ta == Trans::kNo ? Mat::Random(s.m, s.k) : Mat::Random(s.k, s.m)),
        b(s.tb == Trans::kNo ? Mat::Random(s.k, s.n) : Mat::Random(s.n, s.k)),
        c(Mat::Zero(s.m, s.n)) {}
};

enum GemmImpl { kNnGemm = 0, kEigen = 1, kOpenBlas = 2 };

void RunGemm(const GemmShape& s, GemmImpl impl, GemmOperands& o) {
  switch (impl) {
    case kNnGemm:  // called directly: MatMul would send n < 128 (conv1_wgrad) to Eigen
      Gemm(s.ta, s.tb, s.m, s.n, s.k, o.a.data(), o.a.rows(), o.b.data(), o.b.rows(), o.c.data(), s.m, false);
      break;
    case kEigen:
      if (s.tb == Trans::kNo) o.c.noalias() = o.a * o.b;
      else o.c.noalias() = o.a * o.b.transpose();
      break;
    case kOpenBlas:
#if defined(FDB_HAVE_OPENBLAS)
      cblas_sgemm(CblasColMajor, s.ta == Trans::kNo ? CblasNoTrans : CblasTrans,
                  s.tb == Trans::kNo ? CblasNoTrans : CblasTrans, blasint(s.m), blasint(s.n), blasint(s.k), 1.f,
                  o.a.data(), blasint(o.a.rows()), o.b.data(), blasint(o.b.rows()), 0.f, o.c.data(), blasint(s.m));
#endif
      break;
  }
}

// Args: {shape (GemmShapes()), implementation (GemmImpl)}, on one thread.
void BM_GemmShapes(benchmark::State& state) {
  const GemmShape& s = GemmShapes()[size_t(state.range(0))];
  const auto impl = GemmImpl(state.range(1));
  SetThreads(1);
#if defined(FDB_HAVE_OPENBLAS)
  openblas_set_num_threads(1);
#endif
  GemmOperands o(s);
  for (auto _ : state) {
    RunGemm(s, impl, o);
    benchmark::DoNotOptimize(o.c.data());
  }
  const char* impls[] = {"nn::Gemm", "Eigen", "OpenBLAS"};
  state.SetLabel(std::string(s.name) + " " + impls[impl]);
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * double(s.m) * double(s.n) * double(s.k) / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
void GemmShapeArgs(benchmark::internal::Benchmark* b) {
  for (int64_t shape = 0; shape < int64_t(GemmShapes().size()); ++shape) {
    b->Args({shape, kNnGemm});
    b->Args({shape, kEigen});
#if defined(FDB_HAVE_OPENBLAS)
    b->Args({shape, kOpenBlas});
#endif
  }
}
// CPU time, not real time: every implementation runs on the calling thread here, and on a shared
// machine the CPU time is what the product itself costs.
BENCHMARK(BM_GemmShapes)->Apply(GemmShapeArgs)->Unit(benchmark::kMillisecond);

// The same product on 1 and on 2 threads, compared bit for bit: counters `differing` (elements
// whose bits differ) and `max_rel` (largest relative difference). Args: {shape, implementation}.
void BM_ThreadBits(benchmark::State& state) {
  const GemmShape& s = GemmShapes()[size_t(state.range(0))];
  const auto impl = GemmImpl(state.range(1));
  GemmOperands o(s);
  double differing = 0, max_rel = 0;
  for (auto _ : state) {
    Mat out[2];
    for (int t = 0; t < 2; ++t) {
      SetThreads(t + 1);
#if defined(FDB_HAVE_OPENBLAS)
      openblas_set_num_threads(t + 1);
#endif
      o.c.setZero();
      RunGemm(s, impl, o);
      out[t] = o.c;
    }
    differing = 0;
    max_rel = 0;
    for (int64_t i = 0; i < out[0].size(); ++i) {
      const float x = out[0].data()[i], y = out[1].data()[i];
      if (std::memcmp(&x, &y, sizeof x) != 0) {
        ++differing;
        max_rel = std::max(max_rel, std::abs(double(x) - double(y)) / std::max(1e-30, std::abs(double(x))));
      }
    }
  }
  SetThreads(1);
  const char* impls[] = {"nn::Gemm", "Eigen", "OpenBLAS"};
  state.SetLabel(std::string(s.name) + " " + impls[impl]);
  state.counters["differing"] = differing;
  state.counters["elements"] = double(s.m * s.n);
  state.counters["max_rel"] = max_rel;
}
void ThreadBitsArgs(benchmark::internal::Benchmark* b) {
  for (int64_t shape = 0; shape < int64_t(GemmShapes().size()); ++shape) {
    b->Args({shape, kNnGemm});
#if defined(FDB_HAVE_OPENBLAS)
    b->Args({shape, kOpenBlas});
#endif
  }
}
BENCHMARK(BM_ThreadBits)->Apply(ThreadBitsArgs)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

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
