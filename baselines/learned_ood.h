// Learned OOD baselines (paper appendix D.1, "Learned OOD Detector"): one model per training
// set, s_t = f_succ(h_t) - f_fail(h_t) on the window-pooled embedding h_t. Inputs are
// z-scored with the statistics of all training windows (both sets), so the two models see the
// same input scale.
#pragma once

#include <string>
#include <vector>

#include "baselines/embedding_distance.h"
#include "nn/adamw.h"
#include "nn/dense.h"

namespace fdb::baselines {

// Settings shared by the two networks' training loops (AdamW; weight decay as L2).
struct LearnedOodConfig {
  int hidden = 256;
  int output = 64;        // RND embedding width (unused by LogpZO, whose output is d)
  int epochs = 30;
  int batch_size = 256;
  float lr = 1e-3f;
  float weight_decay = 1e-4f;
  template <class V>
  void Visit(V&& v) {
    v("hidden", hidden);
    v("output", output);
    v("epochs", epochs);
    v("batch_size", batch_size);
    v("lr", lr);
    v("weight_decay", weight_decay);
  }
  void Validate(const std::string& m) const {
    Require(hidden >= 1 && output >= 1, m, "hidden and output must be >= 1");
    Require(epochs >= 1, m, "epochs must be >= 1");
    Require(batch_size >= 1, m, "batch_size must be >= 1");
    Require(lr > 0, m, "lr must be > 0");
    Require(weight_decay >= 0, m, "weight_decay must be >= 0");
  }
};

// Base for the two learned detectors: standardisation and one network per set.
class LearnedOod : public ContrastScorer {
 public:
  explicit LearnedOod(LearnedOodConfig c) : config_(c) {}
  // Training loss of set s per epoch (for tests: it should fall).
  const std::vector<double>& losses(int set) const { return losses_[set]; }

 protected:
  void FitSets(const PooledSets& sets, const detector::FitOptions& options) override;
  // builds the network(s) of one set for input dim d
  virtual void Build(int set, int d) = 0;
  virtual void InitParams(int set, core::Rng& rng) = 0;
  // one AdamW step on the batch xb [d, B]; returns the batch loss
  virtual double TrainStep(int set, const nn::Mat& xb, core::Rng& rng) = 0;
  nn::Mat Standardize(const core::MatrixF& w) const;  // -> [d, n] columns

  LearnedOodConfig config_;
  nn::Vec mean_, inv_std_;
  std::vector<double> losses_[2];
};

// RND: fixed random target psi_bar (d -> hidden -> output) and a trained predictor psi
// (d -> hidden -> hidden -> output); f(h) = || psi(h) - psi_bar(h) ||_2, trained with the mean
// squared error on its set.
class Rnd : public LearnedOod {
 public:
  explicit Rnd(LearnedOodConfig c = {}) : LearnedOod(c) {}
  std::string Name() const override { return "rnd"; }
  Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const override;

 protected:
  void Build(int set, int d) override;
  void InitParams(int set, core::Rng& rng) override;
  double TrainStep(int set, const nn::Mat& xb, core::Rng& rng) override;

 private:
  struct Net {
    std::unique_ptr<nn::Mlp> target, predictor;
    nn::ParamLayout tl, pl;
    nn::FloatVector tp, pp, grad;
    std::unique_ptr<nn::AdamW> opt;
    nn::Mlp::Cache tc, pc;
  };
  Net net_[2];
};

// LogpZO as a flow-matching velocity model v(x, t) (d + 1 -> hidden -> hidden -> d), trained
// on x_t = (1 - t) x + t eps with target v = eps - x (t ~ U(0, 1), eps ~ N(0, I));
// f(h) = || h + v(h, 0) ||^2 (in standardised units).
class LogpZO : public LearnedOod {
 public:
  explicit LogpZO(LearnedOodConfig c = {}) : LearnedOod(c) {}
  std::string Name() const override { return "logpzo"; }
  Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const override;

 protected:
  void Build(int set, int d) override;
  void InitParams(int set, core::Rng& rng) override;
  double TrainStep(int set, const nn::Mat& xb, core::Rng& rng) override;

 private:
  struct Net {
    std::unique_ptr<nn::Mlp> v;
    nn::ParamLayout layout;
    nn::FloatVector p, grad;
    std::unique_ptr<nn::AdamW> opt;
    nn::Mlp::Cache cache;
    nn::Mat in, dy;
  };
  Net net_[2];
};

}  // namespace fdb::baselines
