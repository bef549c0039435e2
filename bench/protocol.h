// The evaluation protocol (DESIGN.md "Evaluation protocol", the paper's appendix B): per seed,
// a random seen / unseen task split, a 60 / 10 / 30 split of the seen tasks' episodes into
// train / calibration / eval-seen, and the unseen tasks' episodes for eval-unseen. Thresholds
// for the seen evaluation are calibrated on the calibration successes, for the unseen
// evaluation on the eval-seen successes.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/episode.h"

namespace fdb::bench {

struct ProtocolConfig {
  int seen_tasks = 7;
  int unseen_tasks = 3;
  double train_share = 0.6;  // of each seen task's episodes
  double calib_share = 0.1;  // the rest is eval-seen
};

// Indices into the episode list the split was made from.
struct Split {
  uint64_t seed = 0;
  std::vector<int> seen_tasks, unseen_tasks;  // task ids, sorted
  std::vector<int> train, calib, eval_seen, eval_unseen;
  nlohmann::json ToJson(const std::vector<const core::Episode*>& episodes) const;
};

// Deterministic in (seed, the episodes' ids and tasks): tasks are shuffled with the stream
// (seed, "protocol/tasks"), and each seen task's episodes (sorted by id) with
// (seed, "protocol/episodes", task); each seen task contributes round(60 %) to train, at least
// one and round(10 %) to calibration, and the rest to eval-seen. Throws fdb::Error when the
// episodes do not have exactly seen + unseen tasks, when a seen task has fewer than 3
// episodes, or when the training split lacks a class.
Split MakeSplit(const std::vector<const core::Episode*>& episodes, const ProtocolConfig& config,
                uint64_t seed);

// The paper's split seeds: 0, 1, 2 (the first `n`).
std::vector<uint64_t> SplitSeeds(int n);

}  // namespace fdb::bench
