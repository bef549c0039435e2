#include "nn/heads.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "nn/init.h"

namespace fdb::nn {

namespace {

// GELU in its tanh form, private to the heads so that they build without nn/layers.cc:
//   gelu(x) = 0.5 x (1 + tanh(k (x + c x^3))),  k = sqrt(2/pi), c = 0.044715
constexpr float kGeluK = 0.7978845608028654f;
constexpr float kGeluC = 0.044715f;

template <typename X, typename Y>
void GeluForward(const X& x, Y&& y) {
  const auto a = x.array();
  y.array() = 0.5f * a * (1.f + (kGeluK * (a + kGeluC * a.cube())).tanh());
}

// d = dy * gelu'(x), x the pre-activation
template <typename X, typename D>
void GeluBackwardInPlace(const X& x, D&& d) {
  const auto a = x.array();
  const auto t = (kGeluK * (a + kGeluC * a.cube())).tanh();
  d.array() *= 0.5f * (1.f + t) + 0.5f * a * (1.f - t.square()) * kGeluK * (1.f + 3.f * kGeluC * a.square());
}

// Grows the workspace to hold index i (call before taking references into it: growing moves
// the matrices).
Mat& At(std::vector<Mat>& m, size_t i) {
  if (m.size() <= i) m.resize(i + 1);
  return m[i];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CategoricalHead

namespace {
// slots_ indices
enum CatSlot : size_t { kWh, kBh, kPos, kW1, kB1, kW2, kB2, kWo, kBo, kEmb };
// cache.m indices
enum CatMat : size_t {
  kHProj, kU, kG, kZ1, kR, kS, kLogits, kDLogits, kDS, kDZ1, kDG, kDUH, kDecAcc, kDecU, kDecG,
  kDecZ1, kDecR, kDecS, kDecL, kCatMats
};
}  // namespace

CategoricalHead::CategoricalHead(const CategoricalHeadConfig& config) : c_(config) {
  FDB_CHECK(c_.in_dim > 0 && c_.width > 0 && c_.tokens > 0 && c_.bins > 1);
}

void CategoricalHead::Register(ParamLayout& layout, const std::string& name) {
  const int W = c_.width;
  slots_.clear();
  slots_.push_back(layout.Add(name + ".in.w", W, c_.in_dim));
  slots_.push_back(layout.Add(name + ".in.b", W, 1));
  slots_.push_back(layout.Add(name + ".pos", W, c_.tokens));
  slots_.push_back(layout.Add(name + ".fc1.w", W, W));
  slots_.push_back(layout.Add(name + ".fc1.b", W, 1));
  slots_.push_back(layout.Add(name + ".fc2.w", W, W));
  slots_.push_back(layout.Add(name + ".fc2.b", W, 1));
  slots_.push_back(layout.Add(name + ".out.w", c_.bins, W));
  slots_.push_back(layout.Add(name + ".out.b", c_.bins, 1));
  // E_j for j < tokens - 1 side by side (the last token's value feeds nothing)
  if (c_.tokens > 1) slots_.push_back(layout.Add(name + ".tok_emb", W, (c_.tokens - 1) * c_.bins));
}

void CategoricalHead::Init(float* p, core::Rng& rng) const {
  FDB_CHECK(!slots_.empty());
  const float bin = 1.f / std::sqrt(float(c_.in_dim)), bw = 1.f / std::sqrt(float(c_.width));
  FillUniform(p, slots_[kWh], bin, rng);
  FillUniform(p, slots_[kBh], bin, rng);
  FillUniform(p, slots_[kPos], bw, rng);
  for (size_t s : {kW1, kB1, kW2, kB2, kWo, kBo}) FillUniform(p, slots_[s], bw, rng);
  if (c_.tokens > 1) FillUniform(p, slots_[kEmb], bw, rng);
}

void CategoricalHead::Logits(const float* p, const Mat& h, const std::vector<int32_t>& tokens,
                             Cache& cache, Mat& logits, Mat* states) const {
  FDB_CHECK(!slots_.empty());
  FDB_CHECK(h.rows() == c_.in_dim);
  const int64_t B = h.cols(), K = c_.tokens, N = B * K;
  FDB_CHECK(int64_t(tokens.size()) == N);
  for (int32_t t : tokens) FDB_CHECK(t >= 0 && t < c_.bins);
  auto& m = cache.m;
  At(m, kCatMats);
  FDB_CHECK(&logits != &m[kU] && &logits != &m[kS]);
  Mat& hp = At(m, kHProj);
  hp.noalias() = View(p, slots_[kWh]) * h;
  hp.colwise() += ViewVec(p, slots_[kBh]);
  const auto pos = View(p, slots_[kPos]);
  Mat& u = At(m, kU);
  u.resize(c_.width, N);
  Vec acc(c_.width);
  for (int64_t b = 0; b < B; ++b) {
    acc = hp.col(b);
    for (int64_t i = 0; i < K; ++i) {
      u.col(b * K + i) = acc + pos.col(i);
      if (i + 1 < K)
        acc += CMapVec(p + slots_[kEmb].offset + (i * c_.bins + tokens[size_t(b * K + i)]) * c_.width,
                       c_.width);
    }
  }
  Mat& g = At(m, kG);
  g.resize(c_.width, N);
  GeluForward(u, g);
  Mat& z1 = At(m, kZ1);
  z1.noalias() = View(p, slots_[kW1]) * g;
  z1.colwise() += ViewVec(p, slots_[kB1]);
  Mat& r = At(m, kR);
  r.resize(c_.width, N);
  GeluForward(z1, r);
  Mat& s = At(m, kS);
  s = g;
  s.noalias() += View(p, slots_[kW2]) * r;
  s.colwise() += ViewVec(p, slots_[kB2]);
  logits.noalias() = View(p, slots_[kWo]) * s;
  logits.colwise() += ViewVec(p, slots_[kBo]);
  if (states) *states = s;
}

double CategoricalHead::Loss(const float* p, const Mat& h, const std::vector<int32_t>& targets,
                             Cache& cache, float* grad, Mat* dh) const {
  At(cache.m, kCatMats);
  Mat& logits = cache.m[kLogits];
  Logits(p, h, targets, cache, logits, nullptr);
  auto& m = cache.m;
  const int64_t B = h.cols(), K = c_.tokens, N = B * K;
  const float inv_n = 1.f / float(N);
  Mat& dl = At(m, kDLogits);
  if (grad) dl.resize(c_.bins, N);
  double loss = 0;
  for (int64_t c = 0; c < N; ++c) {
    const auto l = logits.col(c);
    const float mx = l.maxCoeff();
    const double lse = double(mx) + std::log(double((l.array() - mx).exp().sum()));
    const int32_t t = targets[size_t(c)];
    loss += lse - double(l(t));
    if (grad) {
      dl.col(c) = ((l.array() - float(lse)).exp() * inv_n).matrix();
      dl(t, c) -= inv_n;
    }
  }
  loss /= double(N);
  if (!grad) return loss;

  const Mat& g = m[kG];
  const Mat& r = m[kR];
  const Mat& s = m[kS];
  // logits = Wo s + bo
  View(grad, slots_[kWo]).noalias() += dl * s.transpose();
  ViewVec(grad, slots_[kBo]) += dl.rowwise().sum();
  Mat& ds = At(m, kDS);
  ds.noalias() = View(p, slots_[kWo]).transpose() * dl;
  // s = g + W2 r + b2
  View(grad, slots_[kW2]).noalias() += ds * r.transpose();
  ViewVec(grad, slots_[kB2]) += ds.rowwise().sum();
  Mat& dz1 = At(m, kDZ1);
  dz1.noalias() = View(p, slots_[kW2]).transpose() * ds;
  GeluBackwardInPlace(m[kZ1], dz1);  // r = gelu(z1)
  // z1 = W1 g + b1
  View(grad, slots_[kW1]).noalias() += dz1 * g.transpose();
  ViewVec(grad, slots_[kB1]) += dz1.rowwise().sum();
  Mat& du = At(m, kDG);
  du = ds;
  du.noalias() += View(p, slots_[kW1]).transpose() * dz1;
  GeluBackwardInPlace(m[kU], du);  // g = gelu(u)
  // u_{b,i} = Wh h_b + bh + P_i + sum_{j<i} E_j[tok_{b,j}]
  Mat& duh = At(m, kDUH);
  duh.resize(c_.width, B);
  auto dpos = View(grad, slots_[kPos]);
  Vec suffix(c_.width);
  for (int64_t b = 0; b < B; ++b) {
    suffix.setZero();  // sum over i > j of du_{b,i}
    for (int64_t i = K; i-- > 0;) {
      const auto col = du.col(b * K + i);
      if (i + 1 < K)
        MapVec(grad + slots_[kEmb].offset + (i * c_.bins + targets[size_t(b * K + i)]) * c_.width,
               c_.width) += suffix;
      suffix += col;
      dpos.col(i) += col;
    }
    duh.col(b) = suffix;
  }
  ViewVec(grad, slots_[kBh]) += duh.rowwise().sum();
  View(grad, slots_[kWh]).noalias() += duh * h.transpose();
  if (dh) dh->noalias() = View(p, slots_[kWh]).transpose() * duh;
  return loss;
}

void CategoricalHead::Decode(const float* p, const Mat& h, float temperature, core::Rng* rng,
                             Cache& cache, Decoded* out) const {
  FDB_CHECK(!slots_.empty() && out);
  FDB_CHECK(h.rows() == c_.in_dim);
  const bool greedy = !(temperature > 0.f);
  FDB_CHECK(greedy || rng);
  const int64_t B = h.cols(), K = c_.tokens, N = B * K, V = c_.bins, W = c_.width;
  auto& m = cache.m;
  At(m, kCatMats);
  // the uniforms of the inverse-CDF draws, sample-major, taken before any arithmetic
  auto& uni = cache.v;
  if (uni.empty()) uni.resize(1);
  if (!greedy) {
    uni[0].resize(N);
    for (int64_t c = 0; c < N; ++c) uni[0](c) = float(rng->Uniform());
  }
  out->tokens.resize(size_t(N));
  out->prob.resize(size_t(N));
  out->entropy.resize(size_t(N));
  out->states.resize(W, N);
  Mat& acc = At(m, kDecAcc);
  acc.noalias() = View(p, slots_[kWh]) * h;
  acc.colwise() += ViewVec(p, slots_[kBh]);
  Mat& u = At(m, kDecU);
  Mat& g = At(m, kDecG);
  Mat& z1 = At(m, kDecZ1);
  Mat& r = At(m, kDecR);
  Mat& s = At(m, kDecS);
  Mat& l = At(m, kDecL);
  g.resize(W, B);
  r.resize(W, B);
  const auto pos = View(p, slots_[kPos]);
  const auto w1 = View(p, slots_[kW1]), w2 = View(p, slots_[kW2]), wo = View(p, slots_[kWo]);
  const auto b1 = ViewVec(p, slots_[kB1]), b2 = ViewVec(p, slots_[kB2]), bo = ViewVec(p, slots_[kBo]);
  Vec e(V), q(V);
  const float inv_t = greedy ? 1.f : 1.f / temperature;
  for (int64_t i = 0; i < K; ++i) {
    u = acc.colwise() + pos.col(i);
    GeluForward(u, g);
    z1.noalias() = w1 * g;
    z1.colwise() += b1;
    GeluForward(z1, r);
    s = g;
    s.noalias() += w2 * r;
    s.colwise() += b2;
    l.noalias() = wo * s;
    l.colwise() += bo;
    for (int64_t b = 0; b < B; ++b) {
      const int64_t c = b * K + i;
      out->states.col(c) = s.col(b);
      const auto lc = l.col(b);
      int32_t best = 0;
      float mx = lc(0);
      for (int64_t v = 1; v < V; ++v)
        if (lc(v) > mx) mx = lc(v), best = int32_t(v);
      e.array() = (lc.array() - mx).exp();
      const double z = e.cast<double>().sum();
      // temperature-1 entropy: H = log z - sum_v e_v (l_v - mx) / z
      const double el = double((e.array() * (lc.array() - mx)).sum());
      int32_t tok = best;
      if (!greedy) {
        // softmax(l / T) by inverse CDF; the largest logit is also the largest of l / T
        q = ((lc.array() - mx) * inv_t).exp().matrix();
        const double target = double(uni[0](c)) * q.cast<double>().sum();
        double cum = 0;
        tok = int32_t(V - 1);
        for (int64_t v = 0; v < V; ++v) {
          cum += q(v);
          if (cum > target) {
            tok = int32_t(v);
            break;
          }
        }
        // the fallback (rounding left cum below target) must not land on a bin of zero probability
        while (q(tok) == 0.f && tok > 0) --tok;
      }
      out->tokens[size_t(c)] = tok;
      out->prob[size_t(c)] = float(double(e(tok)) / z);
      out->entropy[size_t(c)] = float(std::log(z) - el / z);
      if (i + 1 < K) acc.col(b) += CMapVec(p + slots_[kEmb].offset + (i * V + tok) * W, W);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// FlowHead

namespace {
// slots_: in.wx, in.wt, in.wh, in.b, cond.wh, cond.wt, cond.b, then (w, b, u) for each further
// hidden layer, then out.w, out.b
enum FlowSlot : size_t { kFx, kFt, kFh, kFb, kFCh, kFCt, kFCb, kFFirstHidden };
constexpr size_t kFStride = 3;  // w, b, u per hidden layer l >= 2
// cache.m: fixed matrices, then (z, a) per hidden layer
enum FlowMat : size_t {
  kXt, kTemb, kV, kDCur, kDNext, kHTerm, kTTerm, kZc, kCv, kDc, kCh, kUc, kFLayers
};
// tokens: in.wx, in.pos, in.wc, in.b, cond.wh, cond.wt, cond.b, then (mix, w, b, u) for each
// further layer, then out.w, out.b
enum TokenSlot : size_t { kTx, kTPos, kTWc, kTB, kTCh, kTCt, kTCb, kTFirstHidden };
constexpr size_t kTStride = 4;
// tokens' cache.m: the matrices of FlowMat up to kFLayers, then (z, a, u) per layer
constexpr size_t kTPer = 3;
}  // namespace

FlowHead::FlowHead(const FlowHeadConfig& config) : c_(config) {
  FDB_CHECK(c_.in_dim > 0 && c_.horizon > 0 && c_.action_dim > 0 && c_.width > 0);
  FDB_CHECK(c_.layers >= 2 && c_.time_dim >= 2 && c_.time_dim % 2 == 0 && c_.euler_steps >= 1);
}

void FlowHead::Register(ParamLayout& layout, const std::string& name) {
  if (c_.tokens) return RegisterTokens(layout, name);
  const int W = c_.width;
  slots_.clear();
  slots_.push_back(layout.Add(name + ".in.wx", W, chunk_size()));
  slots_.push_back(layout.Add(name + ".in.wt", W, c_.time_dim));
  slots_.push_back(layout.Add(name + ".in.wh", W, c_.in_dim));
  slots_.push_back(layout.Add(name + ".in.b", W, 1));
  slots_.push_back(layout.Add(name + ".cond.wh", W, c_.in_dim));
  slots_.push_back(layout.Add(name + ".cond.wt", W, c_.time_dim));
  slots_.push_back(layout.Add(name + ".cond.b", W, 1));
  for (int l = 1; l < c_.layers; ++l) {
    slots_.push_back(layout.Add(name + ".hidden" + std::to_string(l) + ".w", W, W));
    slots_.push_back(layout.Add(name + ".hidden" + std::to_string(l) + ".b", W, 1));
    slots_.push_back(layout.Add(name + ".hidden" + std::to_string(l) + ".u", W, W));
  }
  slots_.push_back(layout.Add(name + ".out.w", chunk_size(), W));
  slots_.push_back(layout.Add(name + ".out.b", chunk_size(), 1));
}

void FlowHead::Init(float* p, core::Rng& rng) const {
  FDB_CHECK(!slots_.empty());
  if (c_.tokens) {
    // the first layer is one Linear over [x_t[k]; one-hot k; c], the conditioning one over
    // [h; temb], each further layer one over [u_l; c]; the token mixing starts at none
    const float b0 = 1.f / std::sqrt(float(c_.action_dim + c_.horizon + c_.width));
    const float bc = 1.f / std::sqrt(float(c_.in_dim + c_.time_dim));
    const float bl = 1.f / std::sqrt(float(2 * c_.width));
    const float bw = 1.f / std::sqrt(float(c_.width));
    const size_t so = kTFirstHidden + kTStride * size_t(c_.layers - 1);
    for (size_t s = 0; s < slots_.size(); ++s) {
      const float bound = s < kTCh ? b0 : s < kTFirstHidden ? bc : s < so ? bl : bw;
      FillUniform(p, slots_[s], bound, rng);
    }
    for (int l = 1; l < c_.layers; ++l) View(p, slots_[kTFirstHidden + kTStride * size_t(l - 1)]).setZero();
    return;
  }
  // the first layer is one Linear over [x_t; temb; h], the conditioning one over [h; temb],
  // each further hidden layer one over [a_{l-1}; c]
  const float b0 = 1.f / std::sqrt(float(chunk_size() + c_.time_dim + c_.in_dim));
  const float bc = 1.f / std::sqrt(float(c_.in_dim + c_.time_dim));
  const float bl = 1.f / std::sqrt(float(2 * c_.width));
  const float bw = 1.f / std::sqrt(float(c_.width));
  const size_t so = kFFirstHidden + kFStride * size_t(c_.layers - 1);
  for (size_t s = 0; s < slots_.size(); ++s) {
    const float bound = s < kFCh ? b0 : s < kFFirstHidden ? bc : s < so ? bl : bw;
    FillUniform(p, slots_[s], bound, rng);
  }
}

float FlowHead::SampleTime(core::Rng& rng) {
  const double beta = std::pow(rng.Uniform(), 1.0 / 1.5);  // Beta(1.5, 1): U^(1/a)
  return float(beta * 0.999 + 0.001);
}

namespace {
// openpi's posemb_sincos: periods geometric from 4e-3 to 4, [sin(2 pi t / P_k); cos(...)]
void TimeEmbedding(float t, int dim, float* out) {
  const int half = dim / 2;
  for (int k = 0; k < half; ++k) {
    const double frac = half > 1 ? double(k) / double(half - 1) : 0.0;
    const double period = 4e-3 * std::pow(4.0 / 4e-3, frac);
    const double arg = 6.283185307179586 * double(t) / period;  // 2 pi t / P_k
    out[k] = float(std::sin(arg));
    out[half + k] = float(std::cos(arg));
  }
}
}  // namespace

namespace {
// Both velocity networks' inputs: x_t = t eps + (1 - t) a and the time embedding per column,
// and the conditioning c = gelu(Wch h + Wct temb + bc) (slots 4-6 of either network).
static_assert(size_t(kFCh) == size_t(kTCh) && size_t(kFCt) == size_t(kTCt) && size_t(kFCb) == size_t(kTCb));
void FlowInputs(const float* p, const std::vector<Slot>& slots, int time_dim, const Mat& h, const Mat& actions,
                const Mat& eps, const Vec& t, std::vector<Mat>& m) {
  const int64_t B = h.cols();
  Mat& xt = m[kXt];
  Mat& temb = m[kTemb];
  xt.resize(actions.rows(), B);
  temb.resize(time_dim, B);
  for (int64_t b = 0; b < B; ++b) {
    xt.col(b) = t(b) * eps.col(b) + (1.f - t(b)) * actions.col(b);
    TimeEmbedding(t(b), time_dim, temb.col(b).data());
  }
  Mat& zc = m[kZc];
  Mat& cv = m[kCv];
  zc.noalias() = View(p, slots[kFCh]) * h;
  zc.noalias() += View(p, slots[kFCt]) * temb;
  zc.colwise() += ViewVec(p, slots[kFCb]);
  cv.resize(zc.rows(), zc.cols());
  GeluForward(zc, cv);
}

// The conditioning at one Euler step of either sampler: temb = posemb(t) and
// c = gelu(chterm + Wct temb), with chterm = Wch h + bc computed once per sample.
void StepConditioning(const float* p, const std::vector<Slot>& slots, int time_dim, const Mat& chterm, float t,
                      Vec& temb, Vec& ctemb, Mat& zc, Mat& cv) {
  TimeEmbedding(t, time_dim, temb.data());
  ctemb.noalias() = View(p, slots[kFCt]) * temb;
  zc = chterm;
  zc.colwise() += ctemb;
  cv.resize(zc.rows(), zc.cols());
  GeluForward(zc, cv);
}
}  // namespace

double FlowHead::LossGiven(const float* p, const Mat& h, const Mat& actions, const Mat& eps,
                           const Vec& t, Cache& cache, float* grad, Mat* dh) const {
  FDB_CHECK(!slots_.empty());
  if (c_.tokens) return TokensLossGiven(p, h, actions, eps, t, cache, grad, dh);
  const int64_t B = h.cols(), C = chunk_size(), L = c_.layers;
  FDB_CHECK(h.rows() == c_.in_dim && actions.rows() == C && actions.cols() == B);
  FDB_CHECK(eps.rows() == C && eps.cols() == B && t.size() == B);
  auto& m = cache.m;
  At(m, kFLayers + 2 * size_t(L));
  FlowInputs(p, slots_, c_.time_dim, h, actions, eps, t, m);
  const Mat& xt = m[kXt];
  const Mat& temb = m[kTemb];
  const Mat& zc = m[kZc];
  const Mat& cv = m[kCv];
  // z_1 = Wx x_t + Wt temb + Wh h + b; a_1 = gelu(z_1);
  // z_l = W_l a_{l-1} + b_l + U_l c; a_l = a_{l-1} + gelu(z_l), l >= 2
  Mat& z0 = m[kFLayers];
  z0.noalias() = View(p, slots_[kFx]) * xt;
  z0.noalias() += View(p, slots_[kFt]) * temb;
  z0.noalias() += View(p, slots_[kFh]) * h;
  z0.colwise() += ViewVec(p, slots_[kFb]);
  for (int64_t l = 0; l < L; ++l) {
    Mat& z = m[kFLayers + 2 * l];
    Mat& a = m[kFLayers + 2 * l + 1];
    a.resize(z.rows(), z.cols());
    GeluForward(z, a);
    if (l > 0) a += m[kFLayers + 2 * l - 1];
    if (l + 1 < L) {
      const size_t sw = kFFirstHidden + kFStride * size_t(l);
      Mat& zn = m[kFLayers + 2 * (l + 1)];
      zn.noalias() = View(p, slots_[sw]) * a;
      zn.noalias() += View(p, slots_[sw + 2]) * cv;
      zn.colwise() += ViewVec(p, slots_[sw + 1]);
    }
  }
  const size_t so = kFFirstHidden + kFStride * size_t(L - 1);
  const Mat& alast = m[kFLayers + 2 * L - 1];
  Mat& v = m[kV];
  v.noalias() = View(p, slots_[so]) * alast;
  v.colwise() += ViewVec(p, slots_[so + 1]);
  // v - u with u = eps - a
  v -= eps;
  v += actions;
  const double loss = double(v.squaredNorm()) / double(B * C);
  if (!grad) return loss;
  Mat& d = m[kDCur];  // dL/da_l
  d = v * (2.f / float(B * C));
  View(grad, slots_[so]).noalias() += d * alast.transpose();
  ViewVec(grad, slots_[so + 1]) += d.rowwise().sum();
  Mat& dn = m[kDNext];
  dn.noalias() = View(p, slots_[so]).transpose() * d;
  std::swap(d, dn);
  Mat& dc = m[kDc];
  dc.setZero(zc.rows(), zc.cols());
  for (int64_t l = L; l-- > 1;) {
    // d = dL/da_l; dn = dL/dz_l
    dn = d;
    GeluBackwardInPlace(m[kFLayers + 2 * l], dn);
    const Mat& aprev = m[kFLayers + 2 * l - 1];
    const size_t sw = kFFirstHidden + kFStride * size_t(l - 1);
    View(grad, slots_[sw]).noalias() += dn * aprev.transpose();
    ViewVec(grad, slots_[sw + 1]) += dn.rowwise().sum();
    View(grad, slots_[sw + 2]).noalias() += dn * cv.transpose();
    dc.noalias() += View(p, slots_[sw + 2]).transpose() * dn;
    d.noalias() += View(p, slots_[sw]).transpose() * dn;  // the residual path plus W_l^T dz_l
  }
  GeluBackwardInPlace(m[kFLayers], d);  // d is now dL/dz_1
  View(grad, slots_[kFx]).noalias() += d * xt.transpose();
  View(grad, slots_[kFt]).noalias() += d * temb.transpose();
  View(grad, slots_[kFh]).noalias() += d * h.transpose();
  ViewVec(grad, slots_[kFb]) += d.rowwise().sum();
  GeluBackwardInPlace(zc, dc);  // dL/dzc
  View(grad, slots_[kFCh]).noalias() += dc * h.transpose();
  View(grad, slots_[kFCt]).noalias() += dc * temb.transpose();
  ViewVec(grad, slots_[kFCb]) += dc.rowwise().sum();
  if (dh) {
    dh->noalias() = View(p, slots_[kFh]).transpose() * d;
    dh->noalias() += View(p, slots_[kFCh]).transpose() * dc;
  }
  return loss;
}

double FlowHead::Loss(const float* p, const Mat& h, const Mat& actions, core::Rng& rng,
                      Cache& cache, float* grad, Mat* dh) const {
  const int64_t B = h.cols(), C = chunk_size();
  FDB_CHECK(actions.rows() == C && actions.cols() == B);
  if (cache.v.size() < 1) cache.v.resize(1);
  // past every matrix LossGiven uses: (z, a) per layer, or (z, a, u) with tokens
  Mat& eps = At(cache.m, kFLayers + (c_.tokens ? kTPer : 2) * size_t(c_.layers) + 1);
  Vec& t = cache.v[0];
  eps.resize(C, B);
  t.resize(B);
  for (int64_t b = 0; b < B; ++b) {  // column by column: t_b, then eps[:, b]
    t(b) = SampleTime(rng);
    for (int64_t k = 0; k < C; ++k) eps(k, b) = float(rng.Normal());
  }
  return LossGiven(p, h, actions, eps, t, cache, grad, dh);
}

void FlowHead::Sample(const float* p, const Mat& h, const Mat& noise, Cache& cache, Mat& chunks,
                      Mat* hidden) const {
  FDB_CHECK(!slots_.empty());
  if (c_.tokens) return TokensSample(p, h, noise, cache, chunks, hidden);
  const int64_t N = noise.cols(), C = chunk_size(), L = c_.layers;
  FDB_CHECK(noise.rows() == C && h.rows() == c_.in_dim && (h.cols() == N || h.cols() == 1));
  auto& m = cache.m;
  At(m, kFLayers + 2 * size_t(L));
  // the terms that do not change over the Euler steps, once: Wh h + b and Wch h + bc
  Mat& hterm = m[kHTerm];
  hterm.noalias() = View(p, slots_[kFh]) * h;
  hterm.colwise() += ViewVec(p, slots_[kFb]);
  Mat& chterm = m[kCh];
  chterm.noalias() = View(p, slots_[kFCh]) * h;
  chterm.colwise() += ViewVec(p, slots_[kFCb]);
  Vec temb(c_.time_dim), ctemb(c_.width);
  Mat& tterm = m[kTTerm];
  Mat& zc = m[kZc];
  Mat& cv = m[kCv];
  Mat& uc = m[kUc];
  chunks = noise;
  const int S = c_.euler_steps;
  const float dt = -1.f / float(S);
  const size_t so = kFFirstHidden + kFStride * size_t(L - 1);
  const auto wx = View(p, slots_[kFx]), wt = View(p, slots_[kFt]), wo = View(p, slots_[so]);
  const auto bo = ViewVec(p, slots_[so + 1]);
  Mat& v = m[kV];
  for (int k = 0; k < S; ++k) {
    const float t = 1.f - float(k) / float(S);
    // c = gelu(Wch h + bc + Wct temb), [W, 1] when h is shared: once per step
    StepConditioning(p, slots_, c_.time_dim, chterm, t, temb, ctemb, zc, cv);
    tterm.noalias() = wt * temb;
    Mat& z0 = m[kFLayers];
    z0.noalias() = wx * chunks;
    if (hterm.cols() == N) z0 += hterm;
    else z0.colwise() += hterm.col(0);
    z0.colwise() += tterm.col(0);
    for (int64_t l = 0; l < L; ++l) {
      Mat& z = m[kFLayers + 2 * l];
      Mat& a = m[kFLayers + 2 * l + 1];
      a.resize(z.rows(), z.cols());
      GeluForward(z, a);
      if (l > 0) a += m[kFLayers + 2 * l - 1];
      if (l + 1 < L) {
        const size_t sw = kFFirstHidden + kFStride * size_t(l);
        Mat& zn = m[kFLayers + 2 * (l + 1)];
        uc.noalias() = View(p, slots_[sw + 2]) * cv;
        uc.colwise() += ViewVec(p, slots_[sw + 1]);
        zn.noalias() = View(p, slots_[sw]) * a;
        if (uc.cols() == N) zn += uc;
        else zn.colwise() += uc.col(0);
      }
    }
    const Mat& alast = m[kFLayers + 2 * L - 1];
    v.noalias() = wo * alast;
    v.colwise() += bo;
    chunks += dt * v;
    if (hidden && k + 1 == S) *hidden = alast;
  }
}

// ---- the tokens velocity network ----------------------------------------------------------

void FlowHead::RegisterTokens(ParamLayout& layout, const std::string& name) {
  const int W = c_.width, H = c_.horizon, A = c_.action_dim;
  slots_.clear();
  slots_.push_back(layout.Add(name + ".in.wx", W, A));
  slots_.push_back(layout.Add(name + ".in.pos", W, H));
  slots_.push_back(layout.Add(name + ".in.wc", W, W));
  slots_.push_back(layout.Add(name + ".in.b", W, 1));
  slots_.push_back(layout.Add(name + ".cond.wh", W, c_.in_dim));
  slots_.push_back(layout.Add(name + ".cond.wt", W, c_.time_dim));
  slots_.push_back(layout.Add(name + ".cond.b", W, 1));
  for (int l = 1; l < c_.layers; ++l) {
    const std::string n = name + ".hidden" + std::to_string(l);
    slots_.push_back(layout.Add(n + ".mix", H, H));
    slots_.push_back(layout.Add(n + ".w", W, W));
    slots_.push_back(layout.Add(n + ".b", W, 1));
    slots_.push_back(layout.Add(n + ".u", W, W));
  }
  slots_.push_back(layout.Add(name + ".out.w", A, W));
  slots_.push_back(layout.Add(name + ".out.b", A, 1));
}

namespace {
// adds term's column b (or its only column) to every one of block b's H columns of z
void AddPerBlock(Mat& z, const Mat& term, int64_t H) {
  const int64_t n = z.cols() / H;
  for (int64_t b = 0; b < n; ++b) z.middleCols(b * H, H).colwise() += term.col(term.cols() == 1 ? 0 : b);
}
// out[:, b] = the sum of block b's H columns of d
void SumPerBlock(const Mat& d, int64_t H, Mat& out) {
  const int64_t n = d.cols() / H;
  out.resize(d.rows(), n);
  for (int64_t b = 0; b < n; ++b) out.col(b) = d.middleCols(b * H, H).rowwise().sum();
}
}  // namespace

void FlowHead::TokensForward(const float* p, const float* x, int64_t n, const Mat& cv,
                             Cache& cache) const {
  const int64_t H = c_.horizon, A = c_.action_dim, L = c_.layers;
  auto& m = cache.m;
  At(m, kFLayers + kTPer * size_t(L));
  Mat& term = m[kUc];
  // layer 0: z_0 = Wx x_k + pos_k + (Wc c + b)
  Mat& z0 = m[kFLayers];
  z0.noalias() = View(p, slots_[kTx]) * CMapMat(x, A, n * H);
  const auto pos = View(p, slots_[kTPos]);
  for (int64_t b = 0; b < n; ++b) z0.middleCols(b * H, H) += pos;
  term.noalias() = View(p, slots_[kTWc]) * cv;
  term.colwise() += ViewVec(p, slots_[kTB]);
  AddPerBlock(z0, term, H);
  for (int64_t l = 0; l < L; ++l) {
    Mat& z = m[kFLayers + kTPer * l];
    Mat& a = m[kFLayers + kTPer * l + 1];
    a.resize(z.rows(), z.cols());
    GeluForward(z, a);
    if (l > 0) a += m[kFLayers + kTPer * (l - 1) + 1];
    if (l + 1 == L) break;
    // u = a + a_b T per chunk, then z_{l+1} = W u + (U c + b)
    const size_t sw = kTFirstHidden + kTStride * size_t(l);
    Mat& u = m[kFLayers + kTPer * (l + 1) + 2];
    u = a;
    const auto mix = View(p, slots_[sw]);
    for (int64_t b = 0; b < n; ++b) u.middleCols(b * H, H).noalias() += a.middleCols(b * H, H) * mix;
    Mat& zn = m[kFLayers + kTPer * (l + 1)];
    zn.noalias() = View(p, slots_[sw + 1]) * u;
    term.noalias() = View(p, slots_[sw + 3]) * cv;
    term.colwise() += ViewVec(p, slots_[sw + 2]);
    AddPerBlock(zn, term, H);
  }
  const size_t so = kTFirstHidden + kTStride * size_t(L - 1);
  Mat& v = m[kV];
  v.noalias() = View(p, slots_[so]) * m[kFLayers + kTPer * (L - 1) + 1];
  v.colwise() += ViewVec(p, slots_[so + 1]);
}

double FlowHead::TokensLossGiven(const float* p, const Mat& h, const Mat& actions, const Mat& eps,
                                 const Vec& t, Cache& cache, float* grad, Mat* dh) const {
  const int64_t B = h.cols(), C = chunk_size(), L = c_.layers, H = c_.horizon, A = c_.action_dim;
  FDB_CHECK(h.rows() == c_.in_dim && actions.rows() == C && actions.cols() == B);
  FDB_CHECK(eps.rows() == C && eps.cols() == B && t.size() == B);
  auto& m = cache.m;
  At(m, kFLayers + kTPer * size_t(L));
  FlowInputs(p, slots_, c_.time_dim, h, actions, eps, t, m);
  const Mat& xt = m[kXt];
  const Mat& temb = m[kTemb];
  const Mat& zc = m[kZc];
  const Mat& cv = m[kCv];
  TokensForward(p, xt.data(), B, cv, cache);
  // r = v - (eps - a), token-major: [A, B * H] is [C, B] read column by column
  Mat& v = m[kV];
  v -= CMapMat(eps.data(), A, B * H);
  v += CMapMat(actions.data(), A, B * H);
  const double loss = double(v.squaredNorm()) / double(B * C);
  if (!grad) return loss;
  const size_t so = kTFirstHidden + kTStride * size_t(L - 1);
  Mat& d = m[kDCur];
  d = v * (2.f / float(B * C));
  const Mat& alast = m[kFLayers + kTPer * (L - 1) + 1];
  View(grad, slots_[so]).noalias() += d * alast.transpose();
  ViewVec(grad, slots_[so + 1]) += d.rowwise().sum();
  Mat& da = m[kDNext];  // dL/da_l
  da.noalias() = View(p, slots_[so]).transpose() * d;
  Mat& dc = m[kDc];
  dc.setZero(c_.width, B);
  Mat& sums = m[kTTerm];
  Mat& du = m[kHTerm];
  for (int64_t l = L; l-- > 1;) {
    Mat& dz = m[kDCur];
    dz = da;
    GeluBackwardInPlace(m[kFLayers + kTPer * l], dz);
    const Mat& u = m[kFLayers + kTPer * l + 2];
    const size_t sw = kTFirstHidden + kTStride * size_t(l - 1);
    View(grad, slots_[sw + 1]).noalias() += dz * u.transpose();
    SumPerBlock(dz, H, sums);
    ViewVec(grad, slots_[sw + 2]) += sums.rowwise().sum();
    View(grad, slots_[sw + 3]).noalias() += sums * cv.transpose();
    dc.noalias() += View(p, slots_[sw + 3]).transpose() * sums;
    du.noalias() = View(p, slots_[sw + 1]).transpose() * dz;
    // u = a_{l-1} + a_{l-1,b} T: dT += a_b^T du_b; da_{l-1} = da_l (residual) + du + du_b T^T
    const Mat& aprev = m[kFLayers + kTPer * (l - 1) + 1];
    auto gmix = View(grad, slots_[sw]);
    const auto mix = View(p, slots_[sw]);
    for (int64_t b = 0; b < B; ++b) {
      gmix.noalias() += aprev.middleCols(b * H, H).transpose() * du.middleCols(b * H, H);
      da.middleCols(b * H, H).noalias() += du.middleCols(b * H, H) * mix.transpose();
    }
    da += du;
  }
  Mat& dz = m[kDCur];
  dz = da;
  GeluBackwardInPlace(m[kFLayers], dz);
  View(grad, slots_[kTx]).noalias() += dz * CMapMat(xt.data(), A, B * H).transpose();
  auto gpos = View(grad, slots_[kTPos]);
  for (int64_t b = 0; b < B; ++b) gpos += dz.middleCols(b * H, H);
  SumPerBlock(dz, H, sums);
  ViewVec(grad, slots_[kTB]) += sums.rowwise().sum();
  View(grad, slots_[kTWc]).noalias() += sums * cv.transpose();
  dc.noalias() += View(p, slots_[kTWc]).transpose() * sums;
  GeluBackwardInPlace(zc, dc);  // dL/dzc
  View(grad, slots_[kTCh]).noalias() += dc * h.transpose();
  View(grad, slots_[kTCt]).noalias() += dc * temb.transpose();
  ViewVec(grad, slots_[kTCb]) += dc.rowwise().sum();
  if (dh) dh->noalias() = View(p, slots_[kTCh]).transpose() * dc;
  return loss;
}

void FlowHead::TokensSample(const float* p, const Mat& h, const Mat& noise, Cache& cache,
                            Mat& chunks, Mat* hidden) const {
  const int64_t N = noise.cols(), C = chunk_size(), L = c_.layers, H = c_.horizon;
  FDB_CHECK(noise.rows() == C && h.rows() == c_.in_dim && (h.cols() == N || h.cols() == 1));
  auto& m = cache.m;
  At(m, kFLayers + kTPer * size_t(L));
  Mat& chterm = m[kCh];  // Wch h + bc, once
  chterm.noalias() = View(p, slots_[kTCh]) * h;
  chterm.colwise() += ViewVec(p, slots_[kTCb]);
  Vec temb(c_.time_dim), ctemb(c_.width);
  Mat& zc = m[kZc];
  Mat& cv = m[kCv];
  chunks = noise;
  const int S = c_.euler_steps;
  const float dt = -1.f / float(S);
  for (int k = 0; k < S; ++k) {
    const float t = 1.f - float(k) / float(S);
    StepConditioning(p, slots_, c_.time_dim, chterm, t, temb, ctemb, zc, cv);
    TokensForward(p, chunks.data(), N, cv, cache);
    chunks += dt * CMapMat(m[kV].data(), C, N);
  }
  if (hidden) {
    SumPerBlock(m[kFLayers + kTPer * (L - 1) + 1], H, *hidden);
    *hidden *= 1.f / float(H);
  }
}

}  // namespace fdb::nn
