// The FailureScorer interface (DESIGN.md, "FailureScorer"): Hide-and-Seek and every baseline
// implement it, so the protocol, thresholds and metrics are written once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode.h"

namespace fdb::detector {

// Non-overlapping average pooling of size w over [T,d]; last partial window kept: ceil(T/w) rows.
// Throws fdb::Error for w < 1, an empty input or a non-finite value (naming row and column).
core::MatrixF PoolWindows(const core::MatrixF& x, int w);

// Number of windows of a T-step episode: ceil(T / w).
inline int NumWindows(int T, int w) { return (T + w - 1) / w; }

struct FitOptions {
  int window = 1;       // pooling window; scorers return ceil(T / window) scores per episode
  uint64_t seed = 0;    // every random draw of Fit derives from this seed
  int threads = 1;      // threads Fit may use (results do not depend on it)
  bool quiet = true;    // progress bar off
  // Hide-and-Seek (other scorers ignore these): a file for training progress. Fit saves its
  // state there every checkpoint_seconds, resumes from it when it was written by the same fit
  // (config, seed, training data; anything else is ignored with a warning), and removes it when
  // done, so a killed fit continues with the same bits as an uninterrupted one.
  std::string checkpoint;
  double checkpoint_seconds = 300;
  int stop_after_epochs = 0;  // > 0: save and throw fdb::Error after this many epochs of this call
};

class FailureScorer {
 public:
  virtual ~FailureScorer() = default;
  virtual std::string Name() const = 0;
  // Train on labelled episodes (trajectory-level success labels only).
  virtual void Fit(const std::vector<const core::Episode*>& train, const FitOptions& options) = 0;
  // One score per window (ceil(T / window) values); causal: s_t depends only on windows 1..t.
  virtual std::vector<float> Score(const core::Episode& episode) const = 0;
};

}  // namespace fdb::detector
