#include "baselines/token.h"

#include <algorithm>
#include <cmath>

namespace fdb::baselines {

namespace {
bool UsesProb(TokenStat s) { return s == TokenStat::kMaxNll || s == TokenStat::kMeanNll; }
const core::MatrixF& TokenArray(const core::Episode& e, TokenStat stat, const std::string& method) {
  const auto& a = UsesProb(stat) ? e.token_prob : e.token_entropy;
  const char* name = UsesProb(stat) ? "token_prob" : "token_entropy";
  Require(a.has_value(), method, "episode " + std::to_string(e.id) + " has no " + name);
  Require(a->rows() > 0 && a->cols() > 0, method, "episode " + std::to_string(e.id) + ": empty " + name);
  return *a;
}
}  // namespace

std::vector<double> TokenPerStep(const core::Episode& e, TokenStat stat, const std::string& method) {
  const core::MatrixF& a = TokenArray(e, stat, method);
  const std::string where = "episode " + std::to_string(e.id);
  const int T = e.embeddings.rows() > 0 ? int(e.embeddings.rows()) : e.length;
  Require(T <= 0 || a.rows() == T, method,
          where + ": token statistics have " + std::to_string(a.rows()) + " rows for " +
              std::to_string(T) + " steps");
  const int K = int(a.cols());
  std::vector<double> out(size_t(a.rows()));
  for (int64_t t = 0; t < a.rows(); ++t) {
    double mx = -1e300, sum = 0;
    for (int k = 0; k < K; ++k) {
      const double v = a(t, k);
      Require(std::isfinite(v), method, where + ": non-finite token statistic at step " + std::to_string(t));
      double q;
      if (UsesProb(stat)) {
        Require(v >= 0 && v <= 1, method, where + ": token probability outside [0, 1] at step " + std::to_string(t));
        q = -std::log(std::max(v, 1e-12));
      } else {
        Require(v >= 0, method, where + ": negative token entropy at step " + std::to_string(t));
        q = v;
      }
      mx = std::max(mx, q);
      sum += q;
    }
    const bool use_max = stat == TokenStat::kMaxNll || stat == TokenStat::kMaxEntropy;
    out[size_t(t)] = use_max ? mx : sum / K;
  }
  return out;
}

std::string TokenScorer::Name() const {
  switch (stat_) {
    case TokenStat::kMaxNll: return "max-nll";
    case TokenStat::kMeanNll: return "mean-nll";
    case TokenStat::kMaxEntropy: return "max-entropy";
    case TokenStat::kMeanEntropy: return "mean-entropy";
  }
  return "token";
}

void TokenScorer::Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) {
  Require(options.window >= 1, Name(), "window must be >= 1");
  CheckTrainSet(train, Name(), false);
  int K = 0;
  for (const auto* e : train) {
    const core::MatrixF& a = TokenArray(*e, stat_, Name());
    if (K == 0) K = int(a.cols());
    Require(a.cols() == K, Name(), "episode " + std::to_string(e->id) + ": token count differs from the first episode's");
  }
  K_ = K;
  window_ = options.window;
}

std::vector<float> TokenScorer::Score(const core::Episode& e) const {
  Require(window_ > 0, Name(), "Score called before Fit");
  const core::MatrixF& a = TokenArray(e, stat_, Name());
  Require(a.cols() == K_, Name(),
          "episode " + std::to_string(e.id) + " has " + std::to_string(a.cols()) +
              " tokens per step, the fitted method expects " + std::to_string(K_));
  return PoolSteps(TokenPerStep(e, stat_, Name()), window_);
}

}  // namespace fdb::baselines
