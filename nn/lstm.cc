#include "nn/lstm.h"

#include <cmath>

#include "core/error.h"
#include "nn/gemm.h"
#include "nn/init.h"
#include "nn/threads.h"

namespace fdb::nn {

Lstm::Lstm(int in_dim, int hidden) : d_(in_dim), h_(hidden) {
  FDB_CHECK(in_dim > 0 && hidden > 0);
}

void Lstm::Register(ParamLayout& layout) {
  wx_ = layout.Add("lstm.wx", 4 * h_, d_);
  wh_ = layout.Add("lstm.wh", 4 * h_, h_);
  b_ = layout.Add("lstm.b", 4 * h_, 1);
}

void Lstm::Init(float* p, core::Rng& rng) const {
  const float bound = 1.0f / std::sqrt(float(h_));
  FillUniform(p, wx_, bound, rng);
  FillUniform(p, wh_, bound, rng);
  FillUniform(p, b_, bound, rng);
}

// cache: 0 = gate activations [4H, TB], 1 = c [H, TB], 2 = tanh(c) [H, TB],
//        3 = dG [4H, TB], 4 = dh [H, B], 5 = dc [H, B], 6 = h_{t-1} for dWh
//        (20, 21: ProjectedRecurrence's gathered projection and summed dG)
// cache 0 holds Wx x of every column on entry and the gate activations on return
void Lstm::Recur(const float* p, int T, int B, Mat& y, SeqCache& cache) const {
  const int H = h_;
  const auto wh = View(p, wh_);
  const auto b = ViewVec(p, b_);
  Mat& g = cache.at(0);
  Mat& c = cache.at(1);
  Mat& tc = cache.at(2);
  FDB_CHECK(g.rows() == 4 * H && g.cols() == int64_t(T) * B);
  c.resize(H, g.cols());
  tc.resize(H, g.cols());
  y.resize(H, g.cols());
  g.colwise() += b;
  for (int t = 0; t < T; ++t) {
    const int64_t col = int64_t(t) * B;
    if (t > 0) MatMulAdd(wh, Trans::kNo, y.middleCols(col - B, B), Trans::kNo, g.middleCols(col, B));
    ForColumnChunks(B, [&](int64_t j0, int64_t nb) {
      auto gt = g.middleCols(col + j0, nb);
      SigmoidInPlace(gt.topRows(2 * H));
      TanhInPlace(gt.middleRows(2 * H, H));
      SigmoidInPlace(gt.bottomRows(H));
      auto ct = c.middleCols(col + j0, nb);
      if (t > 0) {
        ct.array() = gt.middleRows(H, H).array() * c.middleCols(col - B + j0, nb).array() +
                     gt.topRows(H).array() * gt.middleRows(2 * H, H).array();
      } else {
        ct.array() = gt.topRows(H).array() * gt.middleRows(2 * H, H).array();
      }
      auto tct = tc.middleCols(col + j0, nb);
      tct.array() = ct.array().tanh();
      y.middleCols(col + j0, nb).array() = gt.bottomRows(H).array() * tct.array();
    });
  }
}

// fills cache 3 with dG and accumulates the recurrent weight and bias gradients
void Lstm::BackRecur(const float* p, const Mat& dy, int T, int B, SeqCache& cache, float* grad) const {
  const int H = h_;
  const auto wh = View(p, wh_);
  Mat& g = cache.at(0);
  Mat& c = cache.at(1);
  Mat& tc = cache.at(2);
  Mat& dg = cache.at(3);
  Mat& dh = cache.at(4);
  Mat& dc = cache.at(5);
  const int64_t n = int64_t(T) * B;  // KeepSequences may have narrowed the batch in place
  FDB_CHECK(cache.cols == n && g.cols() >= n && dy.rows() == H && dy.cols() >= n);
  dg.resize(4 * H, g.cols());
  dh.setZero(H, B);
  dc.setZero(H, B);
  for (int t = T - 1; t >= 0; --t) {
    const int64_t col = int64_t(t) * B;
    ForColumnChunks(B, [&](int64_t j0, int64_t nb) {
      auto gt = g.middleCols(col + j0, nb);
      auto dgt = dg.middleCols(col + j0, nb);
      auto dht = dh.middleCols(j0, nb);
      auto dct = dc.middleCols(j0, nb);
      dht += dy.middleCols(col + j0, nb);
      const auto i = gt.topRows(H).array();
      const auto f = gt.middleRows(H, H).array();
      const auto gg = gt.middleRows(2 * H, H).array();
      const auto o = gt.bottomRows(H).array();
      const auto tct = tc.middleCols(col + j0, nb).array();
      // through h_t = o * tanh(c_t)
      dgt.bottomRows(H).array() = dht.array() * tct * o * (1.f - o);
      dct.array() += dht.array() * o * (1.f - tct.square());
      // through c_t = f * c_{t-1} + i * g
      dgt.topRows(H).array() = dct.array() * gg * i * (1.f - i);
      dgt.middleRows(2 * H, H).array() = dct.array() * i * (1.f - gg.square());
      if (t > 0) {
        dgt.middleRows(H, H).array() = dct.array() * c.middleCols(col - B + j0, nb).array() * f * (1.f - f);
      } else {
        dgt.middleRows(H, H).setZero();
      }
      dct.array() *= f;
    });
    if (t > 0) MatMul(wh, Trans::kYes, dg.middleCols(col, B), Trans::kNo, dh);
  }
  auto gwh = View(grad, wh_);
  auto gb = ViewVec(grad, b_);
  if (T > 1) {
    // h_{t-1} for t >= 1 is the forward output y, which Backward does not receive; it is
    // o * tanh(c), recomputed here into dh-sized blocks is wasteful, so rebuild it once.
    Mat& hprev = cache.at(6);
    hprev.resize(H, g.cols());  // the forward batch's width, so that narrower batches reuse it
    const int64_t np = int64_t(T - 1) * B;
    ForColumnChunks(np, [&](int64_t j0, int64_t nc) {
      hprev.middleCols(j0, nc).array() = g.bottomRows(H).middleCols(j0, nc).array() * tc.middleCols(j0, nc).array();
    });
    MatMulAdd(dg.middleCols(B, np), Trans::kNo, hprev.leftCols(np), Trans::kYes, gwh);
  }
  gb += dg.leftCols(n).rowwise().sum();
}

StreamState Lstm::NewStream(int capacity) const {
  StreamState s;
  s.capacity = capacity;
  s.v = {Vec::Zero(h_), Vec::Zero(h_), Vec::Zero(4 * h_)};  // h, c, gates
  return s;
}

void Lstm::Step(const float* p, const float* xp, StreamState& s, float* yp) const {
  const int H = h_;
  const auto wx = View(p, wx_);
  const auto wh = View(p, wh_);
  const auto b = ViewVec(p, b_);
  CMapVec x(xp, d_);
  Vec& h = s.v[0];
  Vec& c = s.v[1];
  Vec& g = s.v[2];
  g.noalias() = wx * x;
  g.noalias() += wh * h;
  g += b;
  SigmoidInPlace(g.head(2 * H));
  TanhInPlace(g.segment(2 * H, H));
  SigmoidInPlace(g.tail(H));
  c.array() = g.segment(H, H).array() * c.array() + g.head(H).array() * g.segment(2 * H, H).array();
  h.array() = g.tail(H).array() * c.array().tanh();
  MapVec(yp, H) = h;
  ++s.t;
}

}  // namespace fdb::nn
