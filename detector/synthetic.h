// Synthetic trajectories with a known failure onset, for tests and benchmarks: embeddings are
// a slow random walk plus noise; after the onset a failure direction ramps in; some successes
// carry a transient bump along a direction that partly overlaps the failure direction (the
// hardest false positives).
#pragma once

#include <cstdint>
#include <vector>

#include "core/episode.h"

namespace fdb::detector {

struct SyntheticOptions {
  int episodes = 100;
  double failure_rate = 0.5;
  int dim = 16;
  int min_steps = 60, max_steps = 100;
  double signal = 3.0;          // size of the failure shift (in noise units)
  double bump_rate = 0.5;       // share of successes with a transient bump
  double bump_size = 2.0;
  double bump_overlap = 0.3;    // cosine between the bump and the failure direction
  double noise = 1.0;
  uint64_t seed = 0;
};

// Episodes with ids 0..n-1; failures have onset_step set (in environment steps).
std::vector<core::Episode> MakeSyntheticEpisodes(const SyntheticOptions& options);

}  // namespace fdb::detector
