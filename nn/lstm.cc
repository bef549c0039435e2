#include "nn/lstm.h"

#include <cmath>

#include "core/error.h"
#include "nn/init.h"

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
//        3 = dG [4H, TB], 4 = dh [H, B], 5 = dc [H, B]
void Lstm::Forward(const float* p, const Mat& x, int T, int B, Mat& y, SeqCache& cache) const {
  FDB_CHECK(x.rows() == d_ && x.cols() == int64_t(T) * B);
  const int H = h_;
  const auto wx = View(p, wx_);
  const auto wh = View(p, wh_);
  const auto b = ViewVec(p, b_);
  Mat& g = cache.at(0);
  Mat& c = cache.at(1);
  Mat& tc = cache.at(2);
  g.resize(4 * H, x.cols());
  c.resize(H, x.cols());
  tc.resize(H, x.cols());
  y.resize(H, x.cols());
  // input projection of every step in one GEMM
  g.noalias() = wx * x;
  g.colwise() += b;
  for (int t = 0; t < T; ++t) {
    auto gt = g.middleCols(int64_t(t) * B, B);
    if (t > 0) gt.noalias() += wh * y.middleCols(int64_t(t - 1) * B, B);
    SigmoidInPlace(gt.topRows(2 * H));
    TanhInPlace(gt.middleRows(2 * H, H));
    SigmoidInPlace(gt.bottomRows(H));
    auto ct = c.middleCols(int64_t(t) * B, B);
    if (t > 0) {
      ct.array() = gt.middleRows(H, H).array() * c.middleCols(int64_t(t - 1) * B, B).array() +
                   gt.topRows(H).array() * gt.middleRows(2 * H, H).array();
    } else {
      ct.array() = gt.topRows(H).array() * gt.middleRows(2 * H, H).array();
    }
    auto tct = tc.middleCols(int64_t(t) * B, B);
    tct.array() = ct.array().tanh();
    y.middleCols(int64_t(t) * B, B).array() = gt.bottomRows(H).array() * tct.array();
  }
}

void Lstm::Backward(const float* p, const Mat& x, const Mat& dy, int T, int B, SeqCache& cache,
                    float* grad, Mat* dx) const {
  const int H = h_;
  const auto wx = View(p, wx_);
  const auto wh = View(p, wh_);
  Mat& g = cache.at(0);
  Mat& c = cache.at(1);
  Mat& tc = cache.at(2);
  Mat& dg = cache.at(3);
  Mat& dh = cache.at(4);
  Mat& dc = cache.at(5);
  FDB_CHECK(g.cols() == int64_t(T) * B && dy.rows() == H && dy.cols() == g.cols());
  dg.resize(4 * H, g.cols());
  dh.setZero(H, B);
  dc.setZero(H, B);
  for (int t = T - 1; t >= 0; --t) {
    const int64_t col = int64_t(t) * B;
    auto gt = g.middleCols(col, B);
    auto dgt = dg.middleCols(col, B);
    dh += dy.middleCols(col, B);
    const auto i = gt.topRows(H).array();
    const auto f = gt.middleRows(H, H).array();
    const auto gg = gt.middleRows(2 * H, H).array();
    const auto o = gt.bottomRows(H).array();
    const auto tct = tc.middleCols(col, B).array();
    // through h_t = o * tanh(c_t)
    dgt.bottomRows(H).array() = dh.array() * tct * o * (1.f - o);
    dc.array() += dh.array() * o * (1.f - tct.square());
    // through c_t = f * c_{t-1} + i * g
    dgt.topRows(H).array() = dc.array() * gg * i * (1.f - i);
    dgt.middleRows(2 * H, H).array() = dc.array() * i * (1.f - gg.square());
    if (t > 0) {
      dgt.middleRows(H, H).array() = dc.array() * c.middleCols(col - B, B).array() * f * (1.f - f);
    } else {
      dgt.middleRows(H, H).setZero();
    }
    dc.array() *= f;
    if (t > 0) dh.noalias() = wh.transpose() * dgt;
  }
  auto gwx = View(grad, wx_);
  auto gwh = View(grad, wh_);
  auto gb = ViewVec(grad, b_);
  // weight gradients of all steps as single GEMMs
  gwx.noalias() += dg * x.transpose();
  if (T > 1) {
    // h_{t-1} for t >= 1 is the forward output y, which Backward does not receive; it is
    // o * tanh(c), recomputed here into dh-sized blocks is wasteful, so rebuild it once.
    Mat& hprev = cache.at(6);
    hprev.resize(H, int64_t(T - 1) * B);
    hprev.array() = g.bottomRows(H).leftCols(int64_t(T - 1) * B).array() *
                    tc.leftCols(int64_t(T - 1) * B).array();
    gwh.noalias() += dg.rightCols(int64_t(T - 1) * B) * hprev.transpose();
  }
  gb += dg.rowwise().sum();
  if (dx) dx->noalias() = wx.transpose() * dg;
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
