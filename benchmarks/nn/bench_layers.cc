// Conv2d forward + backward (nn/conv.h) on the image encoder's shapes, next to nn::Gemm on the
// same im2col products done as one GEMM each over the whole batch, with GFLOP/s on one thread:
// the ratio BM_Conv2dTrainStep / BM_Im2colGemm is what im2col, col2im and the per-image split
// cost. Both count the same FLOPs: forward 2 MACs, dW 2 MACs, dx 2 MACs (MACs = batch *
// Conv2d::MacsPerImage()). The one-thread rates are per CPU second (no UseRealTime): on a shared
// machine that is the figure that does not depend on how much of a core the process was given.
#include <benchmark/benchmark.h>

#include <vector>

#include "core/random.h"
#include "nn/conv.h"
#include "nn/gemm.h"
#include "nn/threads.h"

namespace fdb::nn {
namespace {

constexpr int kBatch = 64;

// The learned policies' encoder (policies/learned/model.h defaults) on 3x64x64 images:
// conv(3->16, k5, s2, p2) -> 32x32, conv(16->32, k3, s2, p1) -> 16x16, conv(32->64, k3, s2, p1)
// -> 8x8.
struct Layer {
  ImageShape in;
  int out, k, s, p;
};
const Layer kEncoder[] = {
    {{3, 64, 64}, 16, 5, 2, 2},
    {{16, 32, 32}, 32, 3, 2, 1},
    {{32, 16, 16}, 64, 3, 2, 1},
};

void SetFlops(benchmark::State& state, const Conv2d& conv) {
  const double macs = double(kBatch) * conv.MacsPerImage();
  state.counters["GFLOP/s"] = benchmark::Counter(3 * 2 * macs / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

// Arg: layer index. Forward, then backward with dW, db and dx.
void BM_Conv2dTrainStep(benchmark::State& state) {
  const Layer& l = kEncoder[state.range(0)];
  SetThreads(1);
  Conv2d conv(l.in, l.out, l.k, l.s, l.p);
  ParamLayout layout;
  conv.Register(layout, "conv");
  FloatVector p(size_t(layout.size())), g(p.size(), 0.f);
  core::Rng rng(1, "bench");
  conv.Init(p.data(), rng);
  const Mat x = Mat::Random(l.in.size(), kBatch), dy = Mat::Random(conv.out_shape().size(), kBatch);
  Mat y, dx;
  Conv2d::Cache cache;
  for (auto _ : state) {
    conv.Forward(p.data(), x, y, cache);
    conv.Backward(p.data(), x, dy, cache, g.data(), &dx);
    benchmark::DoNotOptimize(dx.data());
    benchmark::DoNotOptimize(g.data());
  }
  SetFlops(state, conv);
}
BENCHMARK(BM_Conv2dTrainStep)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// Forward only (the policy's inference path).
void BM_Conv2dForward(benchmark::State& state) {
  const Layer& l = kEncoder[state.range(0)];
  SetThreads(1);
  Conv2d conv(l.in, l.out, l.k, l.s, l.p);
  ParamLayout layout;
  conv.Register(layout, "conv");
  FloatVector p(size_t(layout.size()));
  core::Rng rng(1, "bench");
  conv.Init(p.data(), rng);
  const Mat x = Mat::Random(l.in.size(), kBatch);
  Mat y;
  Conv2d::Cache cache;
  for (auto _ : state) {
    conv.Forward(p.data(), x, y, cache);
    benchmark::DoNotOptimize(y.data());
  }
  const double macs = double(kBatch) * conv.MacsPerImage();
  state.counters["GFLOP/s"] = benchmark::Counter(2 * macs / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Conv2dForward)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The layer's three products as single nn::Gemm calls over the whole batch (N = B*Ho*Wo
// positions, K = C*k*k, M = out channels). Args: {layer, orientation}. Orientation 0 puts the
// positions on the rows of the forward and dx products, as Conv2d does per image:
//   forward  Y [N, M] = cols [N, K] W^T
//   dW         [M, K] += dY^T [M, N] cols [N, K]
//   dx    dcols [N, K] = dY [N, M] W [M, K]   (W^T stored, as Conv2d does)
// orientation 1 puts them on the columns (Y^T = W cols^T, dcols^T = W^T dY^T), the other way
// nn::Gemm could be used; dW is the same product in both.
void BM_Im2colGemm(benchmark::State& state) {
  const Layer& l = kEncoder[state.range(0)];
  const bool columns = state.range(1) == 1;
  SetThreads(1);
  const Conv2d conv(l.in, l.out, l.k, l.s, l.p);
  const ImageShape o = conv.out_shape();
  const int64_t N = int64_t(kBatch) * o.h * o.w, K = int64_t(l.in.c) * l.k * l.k, M = l.out;
  const Mat cols = Mat::Random(N, K), w = Mat::Random(M, K), wt = w.transpose(), dyv = Mat::Random(N, M);
  Mat y(N, M), dw = Mat::Zero(M, K), dcols(N, K);
  for (auto _ : state) {
    if (columns) {
      Gemm(Trans::kNo, Trans::kYes, M, N, K, w.data(), M, cols.data(), N, y.data(), M, false);
    } else {
      Gemm(Trans::kNo, Trans::kYes, N, M, K, cols.data(), N, w.data(), M, y.data(), N, false);
    }
    Gemm(Trans::kYes, Trans::kNo, M, K, N, dyv.data(), N, cols.data(), N, dw.data(), M, true);
    if (columns) {
      Gemm(Trans::kNo, Trans::kYes, K, N, M, wt.data(), K, dyv.data(), N, dcols.data(), K, false);
    } else {
      Gemm(Trans::kNo, Trans::kYes, N, K, M, dyv.data(), N, wt.data(), K, dcols.data(), N, false);
    }
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(dw.data());
    benchmark::DoNotOptimize(dcols.data());
  }
  SetFlops(state, conv);
}
BENCHMARK(BM_Im2colGemm)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

// The whole encoder's layers, forward and backward (dx of every layer, the first one's
// included although training would skip it), on 1 and 2 threads.
void BM_EncoderTrainStep(benchmark::State& state) {
  SetThreads(int(state.range(0)));
  std::vector<Conv2d> convs;
  ParamLayout layout;
  for (const Layer& l : kEncoder) convs.emplace_back(l.in, l.out, l.k, l.s, l.p);
  for (size_t i = 0; i < convs.size(); ++i) convs[i].Register(layout, "conv" + std::to_string(i));
  FloatVector p(size_t(layout.size())), g(p.size(), 0.f);
  core::Rng rng(1, "bench");
  for (const auto& c : convs) c.Init(p.data(), rng);
  std::vector<Mat> act(convs.size() + 1), grad(convs.size() + 1);
  std::vector<Conv2d::Cache> caches(convs.size());
  act[0] = Mat::Random(kEncoder[0].in.size(), kBatch);
  double macs = 0;
  for (const auto& c : convs) macs += double(kBatch) * c.MacsPerImage();
  for (auto _ : state) {
    for (size_t i = 0; i < convs.size(); ++i) convs[i].Forward(p.data(), act[i], act[i + 1], caches[i]);
    grad.back() = act.back();
    for (size_t i = convs.size(); i-- > 0;)
      convs[i].Backward(p.data(), act[i], grad[i + 1], caches[i], g.data(), &grad[i]);
    benchmark::DoNotOptimize(grad[0].data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(3 * 2 * macs / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EncoderTrainStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace fdb::nn

BENCHMARK_MAIN();
