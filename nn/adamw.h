// AdamW (Loshchilov & Hutter), as PyTorch's torch.optim.AdamW: decoupled weight decay
// p <- p - lr * wd * p, then the bias-corrected Adam step. Applied to the whole flat vector.
#pragma once

#include <cstdint>

#include "nn/params.h"

namespace fdb::nn {

struct AdamWOptions {
  float lr = 5e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 0.1f;
};

class AdamW {
 public:
  AdamW(int64_t size, const AdamWOptions& options);
  void Step(float* params, const float* grad);
  int64_t steps() const { return t_; }
  // The moment estimates, for checkpoints: Restore(m, v, steps) continues exactly where the
  // optimiser that gave them stopped.
  const Vec& first_moment() const { return m_; }
  const Vec& second_moment() const { return v_; }
  void Restore(const Vec& m, const Vec& v, int64_t steps);
  const AdamWOptions& options() const { return opt_; }
  // the learning rate of the next steps (schedules set it before each Step)
  void set_lr(float lr) { opt_.lr = lr; }

 private:
  AdamWOptions opt_;
  Vec m_, v_;
  int64_t t_ = 0;
};

}  // namespace fdb::nn
