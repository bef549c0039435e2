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
  const AdamWOptions& options() const { return opt_; }

 private:
  AdamWOptions opt_;
  Vec m_, v_;
  int64_t t_ = 0;
};

}  // namespace fdb::nn
