// One-layer LSTM with hand-written forward and backward over a time-major batch
// (nn/sequence.h). Gates are stacked [i; f; g; o] as in PyTorch:
//   G = Wx x_t + Wh h_{t-1} + b,  c_t = f * c_{t-1} + i * g,  h_t = o * tanh(c_t).
// The input projection of all steps and all sequences is one GEMM, and so is dWx; only the
// recurrent Wh h_{t-1} term is computed per step.
#pragma once

#include "nn/sequence.h"

namespace fdb::nn {

class Lstm : public ProjectedRecurrence {
 public:
  Lstm(int in_dim, int hidden);
  std::string Kind() const override { return "lstm"; }
  int in_dim() const override { return d_; }
  int out_dim() const override { return h_; }
  void Register(ParamLayout& layout) override;
  void Init(float* params, core::Rng& rng) const override;
  StreamState NewStream(int capacity) const override;
  void Step(const float* params, const float* x, StreamState& state, float* y) const override;
  double ForwardMacsPerStep(int) const override { return 4.0 * h_ * (d_ + h_); }

 private:
  void Recur(const float* params, int T, int B, Mat& y, SeqCache& cache) const override;
  void BackRecur(const float* params, const Mat& dy, int T, int B, SeqCache& cache,
                 float* grad) const override;
  size_t DPreSlot() const override { return 3; }
  std::vector<size_t> ColumnSlots() const override { return {0, 1, 2}; }
  int d_, h_;
  Slot wh_, b_;
};

}  // namespace fdb::nn
