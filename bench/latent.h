// The paper's latent visualisation (its appendix "VLA Latent Visualization"): a policy's step
// embeddings projected to 2-D by PCA, coloured two ways: uniform trajectory-level labelling
// (every step of a failed episode is a failure step) beside onset-aware relabelling (a failed
// episode's steps before the simulator's failure onset count as nominal). PCA rather than
// t-SNE: it is deterministic, has no perplexity to tune, and its axes mean the same thing for
// every point, so the two colourings are of one picture.
#pragma once

#include <string>
#include <vector>

#include "core/episode.h"

namespace fdb::bench {

struct LatentPoint {
  double x = 0, y = 0;
  bool success_episode = false;  // the trajectory's label
  bool after_onset = false;      // a failed episode's step at or after its onset (or any step
                                 // of a failure without a recorded onset)
};

struct LatentProjection {
  std::vector<LatentPoint> points;
  double explained[2] = {0, 0};  // fraction of the variance along each axis
};

// Every `stride`-th step of each episode (stride chosen so that about max_points are used, the
// same for every episode, never below 1); PCA on those steps' embeddings (mean-centred, the
// covariance's two leading eigenvectors, each signed so that its largest-magnitude loading is
// positive). Throws fdb::Error on no episodes, embeddings of different widths, a width below 2
// or non-finite values.
LatentProjection ProjectLatents(const std::vector<const core::Episode*>& episodes, int max_points = 4000);

// The two panels (uniform labels, onset-aware labels) as one PNG (bench/plot.h).
void WriteLatentFigure(const LatentProjection& p, const std::string& title, const std::string& png);

}  // namespace fdb::bench
