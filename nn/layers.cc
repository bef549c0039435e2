// Activations, layer normalisation and token embeddings (nn/layers.h). Every loop is
// element-wise or per column, so results do not depend on nn::Threads().
#include "nn/layers.h"

#include <cmath>

#include "core/error.h"
#include "nn/init.h"

namespace fdb::nn {
namespace {
constexpr float kGeluC = 0.7978845608028654f;  // sqrt(2 / pi)
constexpr float kGeluA = 0.044715f;
}  // namespace

void Gelu(const Mat& x, Mat& y) {
  y.resize(x.rows(), x.cols());
  const auto u = x.array() * (1.f + kGeluA * x.array().square()) * kGeluC;
  y.array() = 0.5f * x.array() * (1.f + u.tanh());
}

void GeluBackward(const Mat& x, const Mat& dy, Mat& dx) {
  FDB_CHECK(dy.rows() == x.rows() && dy.cols() == x.cols());
  dx.resize(x.rows(), x.cols());
  const auto x2 = x.array().square();
  const Eigen::ArrayXXf t = (x.array() * (1.f + kGeluA * x2) * kGeluC).tanh();
  // d/dx [0.5 x (1 + t)] = 0.5 (1 + t) + 0.5 x (1 - t^2) sqrt(2/pi) (1 + 3a x^2)
  dx.array() = dy.array() *
               (0.5f * (1.f + t) + 0.5f * x.array() * (1.f - t.square()) * kGeluC * (1.f + 3.f * kGeluA * x2));
}

void Relu(const Mat& x, Mat& y) {
  y.resize(x.rows(), x.cols());
  y = x.cwiseMax(0.f);
}

void ReluBackward(const Mat& x, const Mat& dy, Mat& dx) {
  FDB_CHECK(dy.rows() == x.rows() && dy.cols() == x.cols());
  dx.resize(x.rows(), x.cols());
  dx.array() = (x.array() > 0.f).select(dy.array(), 0.f);
}

LayerNorm::LayerNorm(int dim, float eps) : dim_(dim), eps_(eps) { FDB_CHECK(dim > 0 && eps > 0); }

void LayerNorm::Register(ParamLayout& layout, const std::string& name) {
  gamma_ = layout.Add(name + ".gamma", dim_, 1);
  beta_ = layout.Add(name + ".beta", dim_, 1);
}

void LayerNorm::Init(float* p) const {
  ViewVec(p, gamma_).setOnes();
  FillZero(p, beta_);
}

void LayerNorm::Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const {
  FDB_CHECK(x.rows() == dim_);
  const int64_t B = x.cols();
  cache.xhat.resize(dim_, B);
  cache.rstd.resize(B);
  y.resize(dim_, B);
  const auto gamma = ViewVec(p, gamma_), beta = ViewVec(p, beta_);
  const float inv_n = 1.f / float(dim_);
  for (int64_t b = 0; b < B; ++b) {
    const float mean = x.col(b).sum() * inv_n;
    auto xh = cache.xhat.col(b);
    xh = x.col(b).array() - mean;
    const float var = xh.squaredNorm() * inv_n;
    const float rstd = 1.f / std::sqrt(var + eps_);
    cache.rstd[b] = rstd;
    xh *= rstd;
    y.col(b) = gamma.cwiseProduct(xh) + beta;
  }
}

void LayerNorm::Backward(const float* p, const Mat& dy, const Cache& cache, float* grad, Mat* dx) const {
  const int64_t B = dy.cols();
  FDB_CHECK(dy.rows() == dim_ && cache.xhat.rows() == dim_ && cache.xhat.cols() == B &&
            cache.rstd.size() == B);
  auto dgamma = ViewVec(grad, gamma_), dbeta = ViewVec(grad, beta_);
  dgamma += dy.cwiseProduct(cache.xhat).rowwise().sum();
  dbeta += dy.rowwise().sum();
  if (!dx) return;
  const auto gamma = ViewVec(p, gamma_);
  const float inv_n = 1.f / float(dim_);
  dx->resize(dim_, B);
  Vec dxhat(dim_);
  for (int64_t b = 0; b < B; ++b) {
    const auto xh = cache.xhat.col(b);
    dxhat = dy.col(b).cwiseProduct(gamma);
    const float mean_d = dxhat.sum() * inv_n;
    const float mean_dx = dxhat.dot(xh) * inv_n;
    dx->col(b) = cache.rstd[b] * (dxhat.array() - mean_d - xh.array() * mean_dx).matrix();
  }
}

Embedding::Embedding(int vocab, int dim) : vocab_(vocab), dim_(dim) { FDB_CHECK(vocab > 0 && dim > 0); }

void Embedding::Register(ParamLayout& layout, const std::string& name) {
  table_ = layout.Add(name + ".table", dim_, vocab_);
}

void Embedding::Init(float* p, core::Rng& rng) const {
  for (int64_t i = 0; i < table_.size(); ++i) p[table_.offset + i] = float(rng.Normal());
}

void Embedding::Forward(const float* p, const std::vector<int32_t>& ids, Mat& y) const {
  const auto table = View(p, table_);
  y.resize(dim_, int64_t(ids.size()));
  for (size_t b = 0; b < ids.size(); ++b) {
    FDB_CHECK_MSG(ids[b] >= 0 && ids[b] < vocab_,
                  "Embedding: id " + std::to_string(ids[b]) + " outside [0, " + std::to_string(vocab_) + ")");
    y.col(int64_t(b)) = table.col(ids[b]);
  }
}

void Embedding::Backward(const std::vector<int32_t>& ids, const Mat& dy, float* grad) const {
  FDB_CHECK(dy.rows() == dim_ && dy.cols() == int64_t(ids.size()));
  auto table = View(grad, table_);
  for (size_t b = 0; b < ids.size(); ++b) {
    FDB_CHECK(ids[b] >= 0 && ids[b] < vocab_);
    table.col(ids[b]) += dy.col(int64_t(b));
  }
}

}  // namespace fdb::nn
