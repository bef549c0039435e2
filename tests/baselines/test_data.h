// Tiny datasets for the baselines tests: the detector's synthetic trajectories plus action
// samples [M, N, H, A] (one inference every `stride` steps) and token statistics [T, K] whose
// spread grows after a failure's onset.
#pragma once

#include <cmath>
#include <vector>

#include "core/random.h"
#include "detector/synthetic.h"

namespace fdb::baselines::testing {

inline std::vector<const core::Episode*> Ptrs(const std::vector<core::Episode>& eps) {
  std::vector<const core::Episode*> out;
  for (const auto& e : eps) out.push_back(&e);
  return out;
}

inline void AddSamplesAndTokens(core::Episode& e, int N, int H, int A, int stride, int K, uint64_t seed) {
  const int T = int(e.embeddings.rows());
  core::Rng rng(seed, "test-samples", uint64_t(e.id));
  const int M = (T + stride - 1) / stride;
  core::TensorF s;
  s.shape = {M, N, H, A};
  s.data.resize(size_t(s.size()));
  e.inference_steps.clear();
  for (int m = 0; m < M; ++m) {
    const int step = m * stride;
    e.inference_steps.push_back(step);
    const bool late = !e.success && e.onset_step && step >= *e.onset_step;
    const double spread = late ? 0.3 : 0.05;
    for (int n = 0; n < N; ++n)
      for (int h = 0; h < H; ++h)
        for (int a = 0; a < A; ++a)
          s.data[size_t(((int64_t(m) * N + n) * H + h) * A + a)] =
              float(0.1 * std::sin(0.1 * (step + h) + a) + spread * rng.Normal());
  }
  e.samples = std::move(s);
  core::MatrixF prob(T, K), ent(T, K);
  for (int t = 0; t < T; ++t) {
    const bool late = !e.success && e.onset_step && t >= *e.onset_step;
    for (int k = 0; k < K; ++k) {
      prob(t, k) = float(late ? 0.2 + 0.5 * rng.Uniform() : 0.6 + 0.4 * rng.Uniform());
      ent(t, k) = float(late ? 1.0 + rng.Uniform() : 0.2 * rng.Uniform());
    }
  }
  e.token_prob = prob;
  e.token_entropy = ent;
}

// n episodes of dim d, 20-30 steps, with samples (N = 5, H = 4, A = 3, every 2 steps) and
// K = 7 token statistics.
inline std::vector<core::Episode> TinyData(int n = 14, int dim = 6, uint64_t seed = 3,
                                           bool extras = true) {
  detector::SyntheticOptions o;
  o.episodes = n;
  o.dim = dim;
  o.min_steps = 20;
  o.max_steps = 30;
  o.seed = seed;
  std::vector<core::Episode> eps = detector::MakeSyntheticEpisodes(o);
  if (extras)
    for (auto& e : eps) AddSamplesAndTokens(e, 5, 4, 3, 2, 7, seed);
  return eps;
}

}  // namespace fdb::baselines::testing
