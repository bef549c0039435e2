#include "baselines/safe.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "nn/threads.h"

namespace fdb::baselines {

std::pair<double, double> InverseClassWeights(int n_success, int n_failure) {
  const double n = double(n_success + n_failure);
  return {n / (n_success + 1.0), n / (n_failure + 1.0)};
}

namespace {
double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }
double Softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }
int64_t TotalSteps(const std::vector<Eigen::VectorXd>& z) {
  int64_t n = 0;
  for (const auto& v : z) n += v.size();
  return std::max<int64_t>(1, n);
}
}  // namespace

double SafeMlpLoss(const std::vector<Eigen::VectorXd>& z, const std::vector<bool>& failed,
                   double w_success, double w_failure, std::vector<Eigen::VectorXd>* dz) {
  FDB_CHECK(z.size() == failed.size());
  const double inv_z = 1.0 / double(TotalSteps(z));
  double loss = 0;
  if (dz) dz->resize(z.size());
  for (size_t i = 0; i < z.size(); ++i) {
    const int64_t T = z[i].size();
    const double w = failed[i] ? w_failure : w_success;
    const double sign = failed[i] ? -1.0 : 1.0;  // dL/ds_t / (w / Z)
    double s = 0;
    for (int64_t t = 0; t < T; ++t) {
      s += Sigmoid(z[i][t]);
      loss += w * inv_z * (failed[i] ? double(t + 1) - s : s);
    }
    if (dz) {
      // p_tau enters every s_t with t >= tau: dL/dp_tau = sign * w / Z * (T - tau)
      Eigen::VectorXd& g = (*dz)[i];
      g.resize(T);
      for (int64_t t = 0; t < T; ++t) {
        const double p = Sigmoid(z[i][t]);
        g[t] = sign * w * inv_z * double(T - t) * p * (1.0 - p);
      }
    }
  }
  return loss;
}

double SafeLstmLoss(const std::vector<Eigen::VectorXd>& z, const std::vector<bool>& failed,
                    double w_success, double w_failure, std::vector<Eigen::VectorXd>* dz) {
  FDB_CHECK(z.size() == failed.size());
  const double inv_z = 1.0 / double(TotalSteps(z));
  double loss = 0;
  if (dz) dz->resize(z.size());
  for (size_t i = 0; i < z.size(); ++i) {
    const int64_t T = z[i].size();
    const double w = failed[i] ? w_failure : w_success;
    const double y = failed[i] ? 1.0 : 0.0;
    if (dz) (*dz)[i].resize(T);
    for (int64_t t = 0; t < T; ++t) {
      const double zt = z[i][t];
      // -log p = softplus(-z), -log(1 - p) = softplus(z)
      loss += w * inv_z * (y * Softplus(-zt) + (1 - y) * Softplus(zt));
      if (dz) (*dz)[i][t] = w * inv_z * (Sigmoid(zt) - y);
    }
  }
  return loss;
}

// ---- SafeBase --------------------------------------------------------------------------------

double SafeBase::L2(float* grad) const {
  double sum = 0;
  for (const auto& s : weights_) {
    const nn::CMapVec w = nn::ViewVec(params_.data(), s);
    sum += double(w.squaredNorm());
    if (grad) nn::ViewVec(grad, s) += config_.l2 * w;
  }
  return 0.5 * config_.l2 * sum;
}

void SafeBase::Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) {
  Require(options.window >= 1, Name(), "window must be >= 1");
  CheckTrainSet(train, Name(), true);
  const int d = int(train.front()->embeddings.cols());
  std::vector<core::MatrixF> pooled;
  std::vector<bool> failed;
  int ns = 0, nf = 0;
  for (const auto* e : train) {
    pooled.push_back(PoolEpisode(*e, options.window, d, Name()));
    failed.push_back(!e->success);
    (e->success ? ns : nf) += 1;
  }
  // z-scoring with the statistics of all training windows
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sq = Eigen::VectorXd::Zero(d);
  int64_t n = 0;
  for (const auto& w : pooled) {
    sum += w.cast<double>().colwise().sum().transpose();
    sq += w.cast<double>().array().square().colwise().sum().matrix().transpose();
    n += w.rows();
  }
  mean_.resize(d);
  inv_std_.resize(d);
  for (int j = 0; j < d; ++j) {
    const double m = sum[j] / double(n), var = std::max(0.0, sq[j] / double(n) - m * m);
    mean_[j] = float(m);
    inv_std_[j] = var > 1e-12 ? float(1.0 / std::sqrt(var)) : 1.f;
  }
  std::vector<nn::Mat> seqs;
  for (const auto& w : pooled)
    seqs.push_back(((w.transpose().colwise() - mean_).array().colwise() * inv_std_.array()).matrix());
  const auto [ws, wf] = InverseClassWeights(ns, nf);
  SetClassWeights(ws, wf);

  core::Rng init(options.seed, Name() + "-init");
  Build(d, init);
  const int old = nn::SetThreads(std::max(1, options.threads));
  nn::AdamWOptions ao;
  ao.lr = config_.lr;
  ao.weight_decay = 0.f;
  nn::AdamW opt(layout_.size(), ao);
  nn::FloatVector grad(params_.size());
  std::vector<int> order(seqs.size());
  std::vector<const nn::Mat*> bx;
  std::vector<bool> bf;
  losses_.clear();
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    core::Rng rng(options.seed, Name() + "-shuffle", uint64_t(epoch));
    for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
    for (size_t i = order.size(); i-- > 1;) std::swap(order[i], order[size_t(rng.UniformInt(0, int(i)))]);
    double total = 0;
    int batches = 0;
    for (size_t start = 0; start < order.size(); start += size_t(config_.batch_size)) {
      bx.clear();
      bf.clear();
      for (size_t k = start; k < std::min(order.size(), start + size_t(config_.batch_size)); ++k) {
        bx.push_back(&seqs[size_t(order[k])]);
        bf.push_back(failed[size_t(order[k])]);
      }
      std::fill(grad.begin(), grad.end(), 0.f);
      total += BatchLoss(bx, bf, grad.data());
      opt.Step(params_.data(), grad.data());
      ++batches;
    }
    losses_.push_back(total / std::max(1, batches));
  }
  nn::SetThreads(old);
  window_ = options.window;
  dim_ = d;
}

std::vector<float> SafeBase::Score(const core::Episode& e) const {
  Require(fitted(), Name(), "Score called before Fit");
  const core::MatrixF w = PoolEpisode(e, window_, dim_, Name());
  const nn::Mat x = ((w.transpose().colwise() - mean_).array().colwise() * inv_std_.array()).matrix();
  return Curve(Logits(x));
}

// ---- SAFE-MLP --------------------------------------------------------------------------------

void SafeMlp::Build(int d, core::Rng& rng) {
  mlp_ = std::make_unique<nn::Mlp>(std::vector<int>{d, config_.hidden, 1});
  layout_ = nn::ParamLayout();
  mlp_->Register(layout_, "safe-mlp");
  params_.assign(size_t(layout_.size()), 0.f);
  mlp_->Init(params_.data(), rng);
  weights_.clear();
  for (const auto& l : mlp_->layers()) weights_.push_back(l.w());
}

Eigen::VectorXd SafeMlp::Logits(const nn::Mat& x) const {
  nn::Mlp::Cache cache;
  return mlp_->Forward(params_.data(), x, cache).row(0).transpose().cast<double>();
}

std::vector<float> SafeMlp::Curve(const Eigen::VectorXd& z) const {
  std::vector<float> s(size_t(z.size()));
  double acc = 0;
  for (int64_t t = 0; t < z.size(); ++t) s[size_t(t)] = float(acc += Sigmoid(z[t]));
  return s;
}

double SafeMlp::BatchLoss(const std::vector<const nn::Mat*>& x, const std::vector<bool>& failed,
                          float* grad) {
  int64_t cols = 0;
  for (const auto* m : x) cols += m->cols();
  nn::Mat all(x.front()->rows(), cols);
  int64_t c = 0;
  for (const auto* m : x) {
    all.middleCols(c, m->cols()) = *m;
    c += m->cols();
  }
  nn::Mlp::Cache cache;
  const nn::Mat& out = mlp_->Forward(params_.data(), all, cache);
  std::vector<Eigen::VectorXd> z(x.size()), dz;
  c = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    z[i] = out.row(0).segment(c, x[i]->cols()).transpose().cast<double>();
    c += x[i]->cols();
  }
  double loss = SafeMlpLoss(z, failed, w_success_, w_failure_, grad ? &dz : nullptr);
  if (grad) {
    nn::Mat dy(1, cols);
    c = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      dy.row(0).segment(c, x[i]->cols()) = dz[i].transpose().cast<float>();
      c += x[i]->cols();
    }
    mlp_->Backward(params_.data(), all, dy, cache, grad, nullptr);
  }
  return loss + L2(grad);
}

// ---- SAFE-LSTM -------------------------------------------------------------------------------

void SafeLstm::Build(int d, core::Rng& rng) {
  lstm_ = std::make_unique<nn::Lstm>(d, config_.hidden);
  head_ = std::make_unique<nn::Dense>(config_.hidden, 1);
  layout_ = nn::ParamLayout();
  lstm_->Register(layout_);
  head_->Register(layout_, "head");
  params_.assign(size_t(layout_.size()), 0.f);
  lstm_->Init(params_.data(), rng);
  head_->Init(params_.data(), rng);
  weights_.clear();
  for (const auto& s : layout_.slots())
    if (s.name.size() < 2 || s.name.substr(s.name.size() - 2) != ".b") weights_.push_back(s);
}

Eigen::VectorXd SafeLstm::Logits(const nn::Mat& x) const {
  nn::SeqCache cache;
  nn::Mat y, z;
  const int T = int(x.cols());
  lstm_->Forward(params_.data(), x, T, 1, y, cache);
  head_->Forward(params_.data(), y, z);
  return z.row(0).transpose().cast<double>();
}

std::vector<float> SafeLstm::Curve(const Eigen::VectorXd& z) const {
  std::vector<float> s(size_t(z.size()));
  for (int64_t t = 0; t < z.size(); ++t) s[size_t(t)] = float(Sigmoid(z[t]));
  return s;
}

double SafeLstm::BatchLoss(const std::vector<const nn::Mat*>& x, const std::vector<bool>& failed,
                           float* grad) {
  const int B = int(x.size());
  int T = 0;
  for (const auto* m : x) T = std::max(T, int(m->cols()));
  // time-major padded batch: column t * B + b is step t of sequence b, zeros after its end
  nn::Mat in = nn::Mat::Zero(x.front()->rows(), int64_t(T) * B);
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < int(x[size_t(b)]->cols()); ++t) in.col(int64_t(t) * B + b) = x[size_t(b)]->col(t);
  nn::SeqCache cache;
  nn::Mat y, out;
  lstm_->Forward(params_.data(), in, T, B, y, cache);
  head_->Forward(params_.data(), y, out);
  std::vector<Eigen::VectorXd> z(static_cast<size_t>(B)), dz;
  for (int b = 0; b < B; ++b) {
    const int len = int(x[size_t(b)]->cols());
    z[size_t(b)].resize(len);
    for (int t = 0; t < len; ++t) z[size_t(b)][t] = out(0, int64_t(t) * B + b);
  }
  double loss = SafeLstmLoss(z, failed, w_success_, w_failure_, grad ? &dz : nullptr);
  if (grad) {
    nn::Mat dout = nn::Mat::Zero(1, int64_t(T) * B), dy, scratch;
    for (int b = 0; b < B; ++b)
      for (int t = 0; t < int(dz[size_t(b)].size()); ++t) dout(0, int64_t(t) * B + b) = float(dz[size_t(b)][t]);
    head_->Backward(params_.data(), y, out, dout, grad, &dy, scratch);
    lstm_->Backward(params_.data(), in, dy, T, B, cache, grad, nullptr);
  }
  return loss + L2(grad);
}

}  // namespace fdb::baselines
