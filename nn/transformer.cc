#include "nn/transformer.h"

#include <cmath>

#include "core/error.h"
#include "nn/init.h"

namespace fdb::nn {

Transformer::Transformer(int in_dim, int width) : d_(in_dim), e_(width) {
  FDB_CHECK(in_dim > 0 && width > 0);
}

float Transformer::Encoding(int t, int i, int width) {
  const double freq = std::pow(10000.0, -double(2 * (i / 2)) / width);
  return float(i % 2 == 0 ? std::sin(t * freq) : std::cos(t * freq));
}

void Transformer::Register(ParamLayout& l) {
  win_ = l.Add("tf.win", e_, d_);
  bin_ = l.Add("tf.bin", e_, 1);
  wq_ = l.Add("tf.wq", e_, e_);
  wk_ = l.Add("tf.wk", e_, e_);
  wv_ = l.Add("tf.wv", e_, e_);
  wo_ = l.Add("tf.wo", e_, e_);
  bo_ = l.Add("tf.bo", e_, 1);
  w1_ = l.Add("tf.w1", e_, e_);
  b1_ = l.Add("tf.b1", e_, 1);
  w2_ = l.Add("tf.w2", e_, e_);
  b2_ = l.Add("tf.b2", e_, 1);
}

void Transformer::Init(float* p, core::Rng& rng) const {
  auto xavier = [&](const Slot& s, float gain) {
    FillUniform(p, s, gain * std::sqrt(6.0f / float(s.rows + s.cols)), rng);
  };
  xavier(win_, 1.f);
  for (const Slot* s : {&wq_, &wk_, &wv_, &w1_}) xavier(*s, 1.f);
  // residual branches start small so that the sum stays near the input scale
  xavier(wo_, 0.5f);
  xavier(w2_, 0.5f);
  for (const Slot* s : {&bin_, &bo_, &b1_, &b2_}) FillZero(p, *s);
}

// cache: 0 e, 1 q, 2 k, 3 v, 4 attention probabilities per sequence [T, T*B] (block b is
// [keys, queries]), 5 a, 6 u, 7 relu(W1 u + b1), plus backward scratch 8..15
void Transformer::Forward(const float* p, const Mat& x, int T, int B, Mat& y,
                          SeqCache& cache) const {
  FDB_CHECK(x.rows() == d_ && x.cols() == int64_t(T) * B);
  const int64_t n = x.cols();
  Mat& e = cache.at(0);
  Mat& q = cache.at(1);
  Mat& k = cache.at(2);
  Mat& v = cache.at(3);
  Mat& prob = cache.at(4);
  Mat& a = cache.at(5);
  Mat& u = cache.at(6);
  Mat& r = cache.at(7);
  Mat& qb = cache.at(8);
  Mat& kb = cache.at(9);
  Mat& vb = cache.at(10);
  Mat& ab = cache.at(11);
  e.resize(e_, n);
  e.noalias() = View(p, win_) * x;
  e.colwise() += ViewVec(p, bin_);
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < e_; ++i) e.middleCols(int64_t(t) * B, B).row(i).array() += Encoding(t, i, e_);
  q.noalias() = View(p, wq_) * e;
  k.noalias() = View(p, wk_) * e;
  v.noalias() = View(p, wv_) * e;
  prob.resize(T, n);
  a.resize(e_, n);
  const float scale = 1.0f / std::sqrt(float(e_));
  qb.resize(e_, T);
  kb.resize(e_, T);
  vb.resize(e_, T);
  ab.resize(e_, T);
  for (int b = 0; b < B; ++b) {
    // gather sequence b (its steps are strided by B)
    for (int t = 0; t < T; ++t) {
      qb.col(t) = q.col(int64_t(t) * B + b);
      kb.col(t) = k.col(int64_t(t) * B + b);
      vb.col(t) = v.col(int64_t(t) * B + b);
    }
    auto pb = prob.middleCols(int64_t(b) * T, T);
    pb.noalias() = (kb.transpose() * qb) * scale;  // [key, query]
    for (int i = 0; i < T; ++i) {
      auto col = pb.col(i);
      const float mx = col.head(i + 1).maxCoeff();
      col.head(i + 1).array() = (col.head(i + 1).array() - mx).exp();
      col.head(i + 1) /= col.head(i + 1).sum();
      col.tail(T - i - 1).setZero();  // keys after the query are masked
    }
    ab.noalias() = vb * pb;
    for (int t = 0; t < T; ++t) a.col(int64_t(t) * B + b) = ab.col(t);
  }
  u = e;
  u.noalias() += View(p, wo_) * a;
  u.colwise() += ViewVec(p, bo_);
  r.noalias() = View(p, w1_) * u;
  r.colwise() += ViewVec(p, b1_);
  r = r.cwiseMax(0.f);
  y = u;
  y.noalias() += View(p, w2_) * r;
  y.colwise() += ViewVec(p, b2_);
}

void Transformer::Backward(const float* p, const Mat& x, const Mat& dy, int T, int B,
                           SeqCache& cache, float* grad, Mat* dx) const {
  const int64_t n = x.cols();
  Mat& e = cache.at(0);
  Mat& q = cache.at(1);
  Mat& k = cache.at(2);
  Mat& v = cache.at(3);
  Mat& prob = cache.at(4);
  Mat& a = cache.at(5);
  Mat& u = cache.at(6);
  Mat& r = cache.at(7);
  Mat& du = cache.at(12);
  Mat& dr = cache.at(13);
  Mat& da = cache.at(14);
  Mat& de = cache.at(15);
  Mat& dq = cache.at(16);
  Mat& dk = cache.at(17);
  Mat& dv = cache.at(18);
  Mat& qb = cache.at(8);
  Mat& kb = cache.at(9);
  Mat& vb = cache.at(10);
  Mat& dab = cache.at(11);
  Mat& dp = cache.at(19);
  Mat& tmp = cache.at(20);
  FDB_CHECK(dy.rows() == e_ && dy.cols() == n && e.cols() == n);
  // feed-forward block with residual
  dr.noalias() = View(p, w2_).transpose() * dy;
  dr.array() *= (r.array() > 0.f).cast<float>();
  View(grad, w2_).noalias() += dy * r.transpose();
  ViewVec(grad, b2_) += dy.rowwise().sum();
  du = dy;
  du.noalias() += View(p, w1_).transpose() * dr;
  View(grad, w1_).noalias() += dr * u.transpose();
  ViewVec(grad, b1_) += dr.rowwise().sum();
  // attention output projection with residual
  da.noalias() = View(p, wo_).transpose() * du;
  View(grad, wo_).noalias() += du * a.transpose();
  ViewVec(grad, bo_) += du.rowwise().sum();
  de = du;
  dq.resize(e_, n);
  dk.resize(e_, n);
  dv.resize(e_, n);
  const float scale = 1.0f / std::sqrt(float(e_));
  dab.resize(e_, T);
  for (int b = 0; b < B; ++b) {
    for (int t = 0; t < T; ++t) {
      qb.col(t) = q.col(int64_t(t) * B + b);
      kb.col(t) = k.col(int64_t(t) * B + b);
      vb.col(t) = v.col(int64_t(t) * B + b);
      dab.col(t) = da.col(int64_t(t) * B + b);
    }
    auto pb = prob.middleCols(int64_t(b) * T, T);
    // a_b = V_b P: dV_b = dA_b P^T, dP = V_b^T dA_b
    tmp.noalias() = dab * pb.transpose();  // dV_b
    for (int t = 0; t < T; ++t) dv.col(int64_t(t) * B + b) = tmp.col(t);
    dp.noalias() = vb.transpose() * dab;  // [key, query]
    // softmax over keys per query column: dS = P * (dP - sum_k P dP)
    for (int i = 0; i < T; ++i) {
      const float s = pb.col(i).dot(dp.col(i));
      dp.col(i).array() = pb.col(i).array() * (dp.col(i).array() - s) * scale;
    }
    // S = K^T Q: dQ = K dS, dK = Q dS^T
    tmp.noalias() = kb * dp;
    for (int t = 0; t < T; ++t) dq.col(int64_t(t) * B + b) = tmp.col(t);
    tmp.noalias() = qb * dp.transpose();
    for (int t = 0; t < T; ++t) dk.col(int64_t(t) * B + b) = tmp.col(t);
  }
  View(grad, wq_).noalias() += dq * e.transpose();
  View(grad, wk_).noalias() += dk * e.transpose();
  View(grad, wv_).noalias() += dv * e.transpose();
  de.noalias() += View(p, wq_).transpose() * dq;
  de.noalias() += View(p, wk_).transpose() * dk;
  de.noalias() += View(p, wv_).transpose() * dv;
  View(grad, win_).noalias() += de * x.transpose();
  ViewVec(grad, bin_) += de.rowwise().sum();
  if (dx) dx->noalias() = View(p, win_).transpose() * de;
}

StreamState Transformer::NewStream(int capacity) const {
  FDB_CHECK(capacity > 0);
  StreamState s;
  s.capacity = capacity;
  // e, q, a, u, r, y-scratch, scores
  s.v = {Vec::Zero(e_), Vec::Zero(e_), Vec::Zero(e_), Vec::Zero(e_), Vec::Zero(e_),
         Vec::Zero(e_), Vec::Zero(capacity)};
  s.k = Mat::Zero(e_, capacity);
  s.val = Mat::Zero(e_, capacity);
  return s;
}

void Transformer::Step(const float* p, const float* xp, StreamState& s, float* yp) const {
  FDB_CHECK(s.t < s.capacity);
  Vec& e = s.v[0];
  Vec& q = s.v[1];
  Vec& a = s.v[2];
  Vec& u = s.v[3];
  Vec& r = s.v[4];
  Vec& sc = s.v[6];
  const int t = s.t;
  e.noalias() = View(p, win_) * CMapVec(xp, d_);
  e += ViewVec(p, bin_);
  for (int i = 0; i < e_; ++i) e[i] += Encoding(t, i, e_);
  q.noalias() = View(p, wq_) * e;
  s.k.col(t).noalias() = View(p, wk_) * e;
  s.val.col(t).noalias() = View(p, wv_) * e;
  auto scores = sc.head(t + 1);
  scores.noalias() = s.k.leftCols(t + 1).transpose() * q;
  scores *= 1.0f / std::sqrt(float(e_));
  const float mx = scores.maxCoeff();
  scores.array() = (scores.array() - mx).exp();
  scores /= scores.sum();
  a.noalias() = s.val.leftCols(t + 1) * scores;
  u = e;
  u.noalias() += View(p, wo_) * a;
  u += ViewVec(p, bo_);
  r.noalias() = View(p, w1_) * u;
  r += ViewVec(p, b1_);
  r = r.cwiseMax(0.f);
  MapVec y(yp, e_);
  y = u;
  y.noalias() += View(p, w2_) * r;
  y += ViewVec(p, b2_);
  ++s.t;
}

}  // namespace fdb::nn
