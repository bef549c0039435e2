// One-layer GRU (PyTorch's equations) over a time-major batch (nn/sequence.h):
//   r = s(Wxr x + bxr + Whr h + bhr),  z = s(Wxz x + bxz + Whz h + bhz),
//   n = tanh(Wxn x + bxn + r * (Whn h + bhn)),  h' = (1 - z) * n + z * h.
#pragma once

#include "nn/sequence.h"

namespace fdb::nn {

class Gru : public SequenceModel {
 public:
  Gru(int in_dim, int hidden);
  std::string Kind() const override { return "gru"; }
  int in_dim() const override { return d_; }
  int out_dim() const override { return h_; }
  void Register(ParamLayout& layout) override;
  void Init(float* params, core::Rng& rng) const override;
  void Forward(const float* params, const Mat& x, int T, int B, Mat& y,
               SeqCache& cache) const override;
  void Backward(const float* params, const Mat& x, const Mat& dy, int T, int B, SeqCache& cache,
                float* grad, Mat* dx) const override;
  void ForwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather, int T,
                       int B, Mat& y, SeqCache& cache) const override;
  void BackwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather,
                        const Mat& dy, int T, int B, SeqCache& cache, float* grad) const override;
  StreamState NewStream(int capacity) const override;
  void Step(const float* params, const float* x, StreamState& state, float* y) const override;
  double ForwardMacsPerStep(int) const override { return 3.0 * h_ * (d_ + h_); }

 private:
  void Recur(const float* params, int T, int B, Mat& y, SeqCache& cache) const;
  void BackRecur(const float* params, const Mat& dy, int T, int B, SeqCache& cache, float* grad) const;
  int d_, h_;
  Slot wx_, wh_, bx_, bh_;
};

}  // namespace fdb::nn
