// One-layer GRU (PyTorch's equations) over a time-major batch (nn/sequence.h):
//   r = s(Wxr x + bxr + Whr h + bhr),  z = s(Wxz x + bxz + Whz h + bhz),
//   n = tanh(Wxn x + bxn + r * (Whn h + bhn)),  h' = (1 - z) * n + z * h.
#pragma once

#include "nn/sequence.h"

namespace fdb::nn {

class Gru : public ProjectedRecurrence {
 public:
  Gru(int in_dim, int hidden);
  std::string Kind() const override { return "gru"; }
  int in_dim() const override { return d_; }
  int out_dim() const override { return h_; }
  void Register(ParamLayout& layout) override;
  void Init(float* params, core::Rng& rng) const override;
  StreamState NewStream(int capacity) const override;
  void Step(const float* params, const float* x, StreamState& state, float* y) const override;
  double ForwardMacsPerStep(int) const override { return 3.0 * h_ * (d_ + h_); }

 private:
  void Recur(const float* params, int T, int B, Mat& y, SeqCache& cache) const override;
  void BackRecur(const float* params, const Mat& dy, int T, int B, SeqCache& cache,
                 float* grad) const override;
  size_t DPreSlot() const override { return 2; }
  std::vector<size_t> ColumnSlots() const override { return {0, 1}; }
  int d_, h_;
  Slot wh_, bx_, bh_;
};

}  // namespace fdb::nn
