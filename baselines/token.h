// Token-uncertainty baselines for autoregressive policies (paper appendix D.4), from the
// per-step token statistics token_prob / token_entropy [T, K]:
//   max-nll:  max_k -log p_t^(k)      mean-nll: (1 / K) sum_k -log p_t^(k)
//   max-entropy: max_k E_t^(k)        mean-entropy: (1 / K) sum_k E_t^(k)
// (p clamped to >= 1e-12). A window's score is the mean of its steps' values (PoolSteps), so
// the scores are causal. No training: Fit only checks the data.
#pragma once

#include <string>
#include <vector>

#include "baselines/common.h"

namespace fdb::baselines {

enum class TokenStat { kMaxNll, kMeanNll, kMaxEntropy, kMeanEntropy };

// Per-step values of one statistic; throws fdb::Error (naming `method` and the episode) when
// the needed array is absent, has T != the episode's steps, or holds non-finite values,
// probabilities outside [0, 1] or negative entropies.
std::vector<double> TokenPerStep(const core::Episode& e, TokenStat stat, const std::string& method);

struct NoConfig {
  template <class V>
  void Visit(V&&) {}
  void Validate(const std::string&) const {}
};

class TokenScorer : public detector::FailureScorer {
 public:
  explicit TokenScorer(TokenStat stat) : stat_(stat) {}
  std::string Name() const override;
  void Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) override;
  std::vector<float> Score(const core::Episode& episode) const override;

 private:
  TokenStat stat_;
  int window_ = 0, K_ = 0;
};

}  // namespace fdb::baselines
