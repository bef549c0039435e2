// One-layer causal Transformer encoder, single head, over a time-major batch (nn/sequence.h):
//   e = Win x + bin + PE(t)               (sinusoidal positional encoding, width E = hidden)
//   a = softmax_causal((Wq e)^T (Wk e) / sqrt(E)) applied to Wv e
//   u = e + Wo a + bo,  y = u + W2 relu(W1 u + b1) + b2
// Layer normalisation is left out (post-residual scale is kept small by initialisation); this is
// the "Transformer" of the backbone ablation, not a general-purpose encoder. Causal attention
// makes padding after a sequence's end invisible to its valid steps.
#pragma once

#include "nn/sequence.h"

namespace fdb::nn {

class Transformer : public SequenceModel {
 public:
  Transformer(int in_dim, int width);
  std::string Kind() const override { return "transformer"; }
  int in_dim() const override { return d_; }
  int out_dim() const override { return e_; }
  void Register(ParamLayout& layout) override;
  void Init(float* params, core::Rng& rng) const override;
  void Forward(const float* params, const Mat& x, int T, int B, Mat& y,
               SeqCache& cache) const override;
  void Backward(const float* params, const Mat& x, const Mat& dy, int T, int B, SeqCache& cache,
                float* grad, Mat* dx) const override;
  StreamState NewStream(int capacity) const override;  // O(t) per step (key / value cache)
  void Step(const float* params, const float* x, StreamState& state, float* y) const override;
  double ForwardMacsPerStep(int T) const override {
    return double(e_) * d_ + 6.0 * e_ * e_ + double(e_) * T;
  }
  static float Encoding(int t, int i, int width);  // PE(t)_i

 private:
  int d_, e_;
  Slot win_, bin_, wq_, wk_, wv_, wo_, bo_, w1_, b1_, w2_, b2_;
};

}  // namespace fdb::nn
