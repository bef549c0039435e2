// Parameter initialisation, documented once:
// - Dense / MLP / heads: weights and biases U(-1/sqrt(in), 1/sqrt(in)) (PyTorch nn.Linear).
// - LSTM / GRU: every weight and bias U(-1/sqrt(H), 1/sqrt(H)) (PyTorch nn.LSTM / nn.GRU).
// - Transformer projections: Xavier uniform U(-sqrt(6/(in+out)), +), biases 0.
#pragma once

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn {

inline void FillUniform(float* p, const Slot& s, float bound, core::Rng& rng) {
  for (int64_t i = 0; i < s.size(); ++i) p[s.offset + i] = float(rng.Uniform(-bound, bound));
}
inline void FillZero(float* p, const Slot& s) {
  for (int64_t i = 0; i < s.size(); ++i) p[s.offset + i] = 0.f;
}

// Elementwise sigmoid through tanh, which Eigen vectorises: s(x) = 0.5 tanh(x/2) + 0.5.
template <typename X>
inline void SigmoidInPlace(X&& x) {
  x.array() = (x.array() * 0.5f).tanh() * 0.5f + 0.5f;
}
template <typename X>
inline void TanhInPlace(X&& x) {
  x.array() = x.array().tanh();
}

}  // namespace fdb::nn
