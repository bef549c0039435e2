#include "nn/gru.h"

#include <cmath>

#include "core/error.h"
#include "nn/gemm.h"
#include "nn/init.h"

namespace fdb::nn {

Gru::Gru(int in_dim, int hidden) : d_(in_dim), h_(hidden) { FDB_CHECK(in_dim > 0 && hidden > 0); }

void Gru::Register(ParamLayout& layout) {
  wx_ = layout.Add("gru.wx", 3 * h_, d_);
  wh_ = layout.Add("gru.wh", 3 * h_, h_);
  bx_ = layout.Add("gru.bx", 3 * h_, 1);
  bh_ = layout.Add("gru.bh", 3 * h_, 1);
}

void Gru::Init(float* p, core::Rng& rng) const {
  const float bound = 1.0f / std::sqrt(float(h_));
  for (const Slot* s : {&wx_, &wh_, &bx_, &bh_}) FillUniform(p, *s, bound, rng);
}

// cache: 0 = x-part pre-activations, then activations [r; z; n] [3H, TB],
//        1 = h-part Wh h + bh [3H, TB], 2 = dGx [3H, TB], 3 = dGh [3H, TB], 4 = dh [H, B],
//        5 = h_{t-1} copy for dWh [H, (T-1)B]
//        (20, 21: ProjectedRecurrence's gathered projection and summed dGx)
// cache 0 holds Wx x of every column on entry
void Gru::Recur(const float* p, int T, int B, Mat& y, SeqCache& cache) const {
  const int H = h_;
  const auto wh = View(p, wh_);
  const auto bx = ViewVec(p, bx_);
  const auto bh = ViewVec(p, bh_);
  Mat& a = cache.at(0);
  Mat& gh = cache.at(1);
  FDB_CHECK(a.rows() == 3 * H && a.cols() == int64_t(T) * B);
  gh.resize(3 * H, a.cols());
  y.resize(H, a.cols());
  a.colwise() += bx;
  for (int t = 0; t < T; ++t) {
    const int64_t col = int64_t(t) * B;
    auto at = a.middleCols(col, B);
    auto ght = gh.middleCols(col, B);
    if (t > 0) {
      MatMulInto(wh, Trans::kNo, y.middleCols(col - B, B), Trans::kNo, ght);
      ght.colwise() += bh;
    } else {
      ght.colwise() = bh;
    }
    at.topRows(2 * H) += ght.topRows(2 * H);
    SigmoidInPlace(at.topRows(2 * H));
    at.bottomRows(H).array() += at.topRows(H).array() * ght.bottomRows(H).array();
    TanhInPlace(at.bottomRows(H));
    auto yt = y.middleCols(col, B);
    const auto z = at.middleRows(H, H).array();
    const auto n = at.bottomRows(H).array();
    if (t > 0) {
      yt.array() = (1.f - z) * n + z * y.middleCols(col - B, B).array();
    } else {
      yt.array() = (1.f - z) * n;
    }
  }
}

// fills cache 2 with dGx and accumulates the recurrent weight and both bias gradients
void Gru::BackRecur(const float* p, const Mat& dy, int T, int B, SeqCache& cache, float* grad) const {
  const int H = h_;
  const auto wh = View(p, wh_);
  const auto bh = ViewVec(p, bh_);
  Mat& a = cache.at(0);
  Mat& gh = cache.at(1);
  Mat& dgx = cache.at(2);
  Mat& dgh = cache.at(3);
  Mat& dh = cache.at(4);
  Mat& hprev = cache.at(5);
  const int64_t n = int64_t(T) * B;  // KeepSequences may have narrowed the batch in place
  FDB_CHECK(cache.cols == n && a.cols() >= n && gh.cols() >= n && dy.rows() == H && dy.cols() >= n);
  dgx.resize(3 * H, a.cols());
  dgh.resize(3 * H, a.cols());
  dh.setZero(H, B);
  // rebuild h_t from the activations: h_t = (1 - z) n + z h_{t-1}
  hprev.resize(H, a.cols());
  for (int t = 0; t < T; ++t) {
    const int64_t col = int64_t(t) * B;
    const auto z = a.middleCols(col, B).middleRows(H, H).array();
    const auto n = a.middleCols(col, B).bottomRows(H).array();
    if (t > 0) {
      hprev.middleCols(col, B).array() = (1.f - z) * n + z * hprev.middleCols(col - B, B).array();
    } else {
      hprev.middleCols(col, B).array() = (1.f - z) * n;
    }
  }
  for (int t = T - 1; t >= 0; --t) {
    const int64_t col = int64_t(t) * B;
    auto at = a.middleCols(col, B);
    const auto r = at.topRows(H).array();
    const auto z = at.middleRows(H, H).array();
    const auto n = at.bottomRows(H).array();
    auto dgxt = dgx.middleCols(col, B);
    auto dght = dgh.middleCols(col, B);
    dh += dy.middleCols(col, B);
    // dn pre-activation
    dgxt.bottomRows(H).array() = dh.array() * (1.f - z) * (1.f - n.square());
    dght.bottomRows(H).array() = dgxt.bottomRows(H).array() * r;
    // dr pre-activation: n's argument has r * gh_n
    dgxt.topRows(H).array() =
        dgxt.bottomRows(H).array() * gh.middleCols(col, B).bottomRows(H).array() * r * (1.f - r);
    // dz pre-activation: h' = (1 - z) n + z h
    if (t > 0) {
      dgxt.middleRows(H, H).array() =
          dh.array() * (hprev.middleCols(col - B, B).array() - n) * z * (1.f - z);
    } else {
      dgxt.middleRows(H, H).array() = dh.array() * (-n) * z * (1.f - z);
    }
    dght.topRows(2 * H) = dgxt.topRows(2 * H);
    if (t > 0) {
      dh.array() *= z;
      MatMulAdd(wh, Trans::kYes, dght, Trans::kNo, dh);
    }
  }
  (void)bh;
  auto gwh = View(grad, wh_);
  if (T > 1) {
    MatMulAdd(dgh.middleCols(B, int64_t(T - 1) * B), Trans::kNo, hprev.leftCols(int64_t(T - 1) * B), Trans::kYes, gwh);
  }
  ViewVec(grad, bx_) += dgx.leftCols(n).rowwise().sum();
  ViewVec(grad, bh_) += dgh.leftCols(n).rowwise().sum();
}

StreamState Gru::NewStream(int capacity) const {
  StreamState s;
  s.capacity = capacity;
  s.v = {Vec::Zero(h_), Vec::Zero(3 * h_), Vec::Zero(3 * h_)};  // h, x-part, h-part
  return s;
}

void Gru::Step(const float* p, const float* xp, StreamState& s, float* yp) const {
  const int H = h_;
  const auto wx = View(p, wx_);
  const auto wh = View(p, wh_);
  Vec& h = s.v[0];
  Vec& a = s.v[1];
  Vec& gh = s.v[2];
  a.noalias() = wx * CMapVec(xp, d_);
  a += ViewVec(p, bx_);
  gh.noalias() = wh * h;
  gh += ViewVec(p, bh_);
  a.head(2 * H) += gh.head(2 * H);
  SigmoidInPlace(a.head(2 * H));
  a.tail(H).array() += a.head(H).array() * gh.tail(H).array();
  TanhInPlace(a.tail(H));
  h.array() = (1.f - a.segment(H, H).array()) * a.tail(H).array() + a.segment(H, H).array() * h.array();
  MapVec(yp, H) = h;
  ++s.t;
}

}  // namespace fdb::nn
