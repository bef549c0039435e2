// Classifier baselines: SAFE (Gu et al. 2025; paper appendix D.3) on window-pooled embeddings,
// z-scored with the training windows' statistics. Both variants weight each episode's loss by
// the inverse class frequency w_c = 1 / freq_c, freq_c = (n_c + 1) / N (N training episodes),
// and add (l2 / 2) ||W||^2 over weight matrices only (biases are not regularised); optimiser
// Adam (nn::AdamW with weight_decay 0, so the L2 term is the only regulariser).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "baselines/common.h"
#include "nn/adamw.h"
#include "nn/dense.h"
#include "nn/lstm.h"

namespace fdb::baselines {

struct SafeConfig {
  int hidden = 256;
  int epochs = 100;
  int batch_size = 32;  // episodes per step
  float lr = 1e-3f;
  float l2 = 1e-3f;
  template <class V>
  void Visit(V&& v) {
    v("hidden", hidden);
    v("epochs", epochs);
    v("batch_size", batch_size);
    v("lr", lr);
    v("l2", l2);
  }
  void Validate(const std::string& m) const {
    Require(hidden >= 1, m, "hidden must be >= 1");
    Require(epochs >= 1, m, "epochs must be >= 1");
    Require(batch_size >= 1, m, "batch_size must be >= 1");
    Require(lr > 0, m, "lr must be > 0");
    Require(l2 >= 0, m, "l2 must be >= 0");
  }
};

// Class weights (w_success, w_failure) of a training set with n_s successes and n_f failures.
std::pair<double, double> InverseClassWeights(int n_success, int n_failure);

// The losses on a batch of episodes. z[i] are the per-window logits of episode i; p = sigmoid(z).
// Both are normalised by Z = the number of windows in the batch; dz (when given) gets dL/dz.
// SAFE-MLP (paper eq. L_MLP), with s_t = sum_{tau <= t} p_tau and t counted from 1:
//   L = (1 / Z) sum_i w_i [ y_i sum_t (t - s_t) + (1 - y_i) sum_t s_t ].
double SafeMlpLoss(const std::vector<Eigen::VectorXd>& z, const std::vector<bool>& failed,
                   double w_success, double w_failure, std::vector<Eigen::VectorXd>* dz);
// SAFE-LSTM: L = -(1 / Z) sum_i w_i sum_t [ y_i log p_t + (1 - y_i) log(1 - p_t) ].
double SafeLstmLoss(const std::vector<Eigen::VectorXd>& z, const std::vector<bool>& failed,
                    double w_success, double w_failure, std::vector<Eigen::VectorXd>* dz);

class SafeBase : public detector::FailureScorer {
 public:
  explicit SafeBase(SafeConfig c) : config_(c) {}
  void Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) final;
  std::vector<float> Score(const core::Episode& episode) const final;
  // Per-window logits of one standardised episode [d, n].
  virtual Eigen::VectorXd Logits(const nn::Mat& x) const = 0;
  // Score curve from logits (cumulative sigmoid for the MLP, sigmoid for the LSTM).
  virtual std::vector<float> Curve(const Eigen::VectorXd& z) const = 0;
  // The batch loss and, when grad is given, dL/dparams (+ the L2 term) accumulated into it.
  virtual double BatchLoss(const std::vector<const nn::Mat*>& x, const std::vector<bool>& failed,
                           float* grad) = 0;
  const std::vector<double>& losses() const { return losses_; }
  nn::FloatVector& params() { return params_; }
  bool fitted() const { return dim_ > 0; }
  // Builds the network for input dim d and initialises it from `rng` (Fit calls this).
  virtual void Build(int d, core::Rng& rng) = 0;
  void SetClassWeights(double ws, double wf) { w_success_ = ws, w_failure_ = wf; }

 protected:
  double L2(float* grad) const;  // (l2 / 2) ||W||^2 over weight slots; adds l2 W to grad
  SafeConfig config_;
  nn::ParamLayout layout_;
  nn::FloatVector params_;
  std::vector<nn::Slot> weights_;  // the slots the L2 term covers
  double w_success_ = 1, w_failure_ = 1;

 private:
  int window_ = 1, dim_ = 0;
  nn::Vec mean_, inv_std_;
  std::vector<double> losses_;
};

// SAFE-MLP: per window Linear(d, hidden) - ReLU - Linear(hidden, 1) - sigmoid; the score is the
// cumulative sum of the sigmoids (so 0 <= s_t <= t).
class SafeMlp : public SafeBase {
 public:
  explicit SafeMlp(SafeConfig c = {}) : SafeBase(c) {}
  std::string Name() const override { return "safe-mlp"; }
  void Build(int d, core::Rng& rng) override;
  Eigen::VectorXd Logits(const nn::Mat& x) const override;
  std::vector<float> Curve(const Eigen::VectorXd& z) const override;
  double BatchLoss(const std::vector<const nn::Mat*>& x, const std::vector<bool>& failed,
                   float* grad) override;

 private:
  std::unique_ptr<nn::Mlp> mlp_;
};

// SAFE-LSTM: one LSTM layer (hidden units) over the full window history, Linear(hidden, 1),
// sigmoid per window; BCE with the trajectory label at every window.
class SafeLstm : public SafeBase {
 public:
  explicit SafeLstm(SafeConfig c = {}) : SafeBase(c) {}
  std::string Name() const override { return "safe-lstm"; }
  void Build(int d, core::Rng& rng) override;
  Eigen::VectorXd Logits(const nn::Mat& x) const override;
  std::vector<float> Curve(const Eigen::VectorXd& z) const override;
  double BatchLoss(const std::vector<const nn::Mat*>& x, const std::vector<bool>& failed,
                   float* grad) override;

 private:
  std::unique_ptr<nn::Lstm> lstm_;
  std::unique_ptr<nn::Dense> head_;
};

}  // namespace fdb::baselines
