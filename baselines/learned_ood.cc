#include "baselines/learned_ood.h"

#include <algorithm>
#include <cmath>

#include "nn/adamw.h"

namespace fdb::baselines {

void LearnedOod::FitSets(const PooledSets& sets, const detector::FitOptions& options) {
  const int d = sets.dim;
  // z-scoring with the statistics of both sets together
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sq = Eigen::VectorXd::Zero(d);
  for (const core::MatrixF* x : {&sets.success, &sets.failure}) {
    sum += x->cast<double>().colwise().sum().transpose();
    sq += x->cast<double>().array().square().colwise().sum().matrix().transpose();
  }
  const double n = double(sets.success.rows() + sets.failure.rows());
  mean_.resize(d);
  inv_std_.resize(d);
  for (int j = 0; j < d; ++j) {
    const double m = sum[j] / n, var = std::max(0.0, sq[j] / n - m * m);
    mean_[j] = float(m);
    inv_std_[j] = var > 1e-12 ? float(1.0 / std::sqrt(var)) : 1.f;
  }
  const core::MatrixF* x[2] = {&sets.success, &sets.failure};
  for (int s = 0; s < 2; ++s) {
    Build(s, d);
    core::Rng init(options.seed, Name() + "-init", uint64_t(s));
    InitParams(s, init);
    const nn::Mat data = Standardize(*x[s]);
    const int64_t rows = data.cols();
    std::vector<int64_t> order(static_cast<size_t>(rows));
    nn::Mat xb;
    losses_[s].clear();
    for (int epoch = 0; epoch < config_.epochs; ++epoch) {
      core::Rng rng(options.seed, Name() + "-epoch-" + std::to_string(s), uint64_t(epoch));
      for (int64_t i = 0; i < rows; ++i) order[size_t(i)] = i;
      for (int64_t i = rows; i-- > 1;) std::swap(order[size_t(i)], order[size_t(rng.UniformInt(0, int(i)))]);
      double total = 0;
      int batches = 0;
      for (int64_t start = 0; start < rows; start += config_.batch_size) {
        const int64_t b = std::min<int64_t>(config_.batch_size, rows - start);
        xb.resize(d, b);
        for (int64_t j = 0; j < b; ++j) xb.col(j) = data.col(order[size_t(start + j)]);
        total += TrainStep(s, xb, rng);
        ++batches;
      }
      losses_[s].push_back(total / std::max(1, batches));
    }
  }
}

nn::Mat LearnedOod::Standardize(const core::MatrixF& w) const {
  return ((w.transpose().colwise() - mean_).array().colwise() * inv_std_.array()).matrix();
}

namespace {
nn::AdamWOptions Adam(const LearnedOodConfig& c) {
  nn::AdamWOptions o;
  o.lr = c.lr;
  o.weight_decay = c.weight_decay;
  return o;
}
}  // namespace

// ---- RND -------------------------------------------------------------------------------------

void Rnd::Build(int s, int d) {
  Net& n = net_[s];
  n.target = std::make_unique<nn::Mlp>(std::vector<int>{d, config_.hidden, config_.output});
  n.predictor =
      std::make_unique<nn::Mlp>(std::vector<int>{d, config_.hidden, config_.hidden, config_.output});
  n.tl = nn::ParamLayout();
  n.pl = nn::ParamLayout();
  n.target->Register(n.tl, "target");
  n.predictor->Register(n.pl, "predictor");
  n.tp.assign(size_t(n.tl.size()), 0.f);
  n.pp.assign(size_t(n.pl.size()), 0.f);
  n.grad.assign(size_t(n.pl.size()), 0.f);
  n.opt = std::make_unique<nn::AdamW>(n.pl.size(), Adam(config_));
}

void Rnd::InitParams(int s, core::Rng& rng) {
  net_[s].target->Init(net_[s].tp.data(), rng);
  net_[s].predictor->Init(net_[s].pp.data(), rng);
}

double Rnd::TrainStep(int s, const nn::Mat& xb, core::Rng&) {
  Net& n = net_[s];
  const nn::Mat target = n.target->Forward(n.tp.data(), xb, n.tc);
  const nn::Mat& pred = n.predictor->Forward(n.pp.data(), xb, n.pc);
  // loss = mean over the batch of || pred - target ||^2
  const nn::Mat diff = pred - target;
  const double loss = double(diff.squaredNorm()) / double(xb.cols());
  const nn::Mat dy = diff * (2.f / float(xb.cols()));
  std::fill(n.grad.begin(), n.grad.end(), 0.f);
  n.predictor->Backward(n.pp.data(), xb, dy, n.pc, n.grad.data(), nullptr);
  n.opt->Step(n.pp.data(), n.grad.data());
  return loss;
}

Eigen::VectorXf Rnd::Distance(int s, const core::MatrixF& w) const {
  const Net& n = net_[s];
  const nn::Mat x = Standardize(w);
  nn::Mlp::Cache tc, pc;
  const nn::Mat target = n.target->Forward(n.tp.data(), x, tc);
  const nn::Mat& pred = n.predictor->Forward(n.pp.data(), x, pc);
  return (pred - target).colwise().norm().transpose();
}

// ---- LogpZO ----------------------------------------------------------------------------------

void LogpZO::Build(int s, int d) {
  Net& n = net_[s];
  n.v = std::make_unique<nn::Mlp>(std::vector<int>{d + 1, config_.hidden, config_.hidden, d});
  n.layout = nn::ParamLayout();
  n.v->Register(n.layout, "velocity");
  n.p.assign(size_t(n.layout.size()), 0.f);
  n.grad.assign(size_t(n.layout.size()), 0.f);
  n.opt = std::make_unique<nn::AdamW>(n.layout.size(), Adam(config_));
}

void LogpZO::InitParams(int s, core::Rng& rng) { net_[s].v->Init(net_[s].p.data(), rng); }

double LogpZO::TrainStep(int s, const nn::Mat& xb, core::Rng& rng) {
  Net& n = net_[s];
  const int d = int(xb.rows());
  const int64_t b = xb.cols();
  n.in.resize(d + 1, b);
  nn::Mat target(d, b);
  for (int64_t j = 0; j < b; ++j) {
    const float t = float(rng.Uniform());
    for (int i = 0; i < d; ++i) {
      const float eps = float(rng.Normal());
      n.in(i, j) = (1.f - t) * xb(i, j) + t * eps;
      target(i, j) = eps - xb(i, j);
    }
    n.in(d, j) = t;
  }
  const nn::Mat& v = n.v->Forward(n.p.data(), n.in, n.cache);
  // loss = mean over the batch and the dimensions of (v - target)^2
  const nn::Mat diff = v - target;
  const double scale = 1.0 / (double(b) * d);
  const double loss = double(diff.squaredNorm()) * scale;
  n.dy = diff * float(2.0 * scale);
  std::fill(n.grad.begin(), n.grad.end(), 0.f);
  n.v->Backward(n.p.data(), n.in, n.dy, n.cache, n.grad.data(), nullptr);
  n.opt->Step(n.p.data(), n.grad.data());
  return loss;
}

Eigen::VectorXf LogpZO::Distance(int s, const core::MatrixF& w) const {
  const Net& n = net_[s];
  const nn::Mat x = Standardize(w);
  nn::Mat in(x.rows() + 1, x.cols());
  in.topRows(x.rows()) = x;
  in.row(x.rows()).setZero();  // t = 0
  nn::Mlp::Cache cache;
  const nn::Mat& v = n.v->Forward(n.p.data(), in, cache);
  return (x + v).colwise().squaredNorm().transpose();
}

}  // namespace fdb::baselines
