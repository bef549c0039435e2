// `fdbench collect` and `fdbench info` as library functions (STYLE.md 4): the executable parses
// flags and calls these; tests call them with tiny budgets.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "bench/rollout.h"
#include "core/dataset.h"
#include "sim/task.h"

namespace fdb::bench {

// One shard of a collection (`fdbench collect --shard I/N`): the episodes whose id is I modulo N.
// Ids are task * episodes_per_task + k, so each shard holds about 1/N of every task's episodes
// (balanced across tasks of different cost) whatever the jobs or machines (bench/merge.h).
struct Shard {
  int index = 0;  // I in [0, count)
  int count = 1;  // N >= 1; 1 = unsharded
  bool Holds(int episode_id) const { return episode_id % count == index; }
};
// "I/N" with 0 <= I < N; anything else is an fdb::Error naming the option.
Shard ParseShard(const std::string& text, const std::string& option = "--shard");

struct CollectConfig {
  std::string suite = "libero10";
  std::vector<int> tasks;        // task ids; empty = every task of the suite
  std::string policy = "scripted";
  int episodes_per_task = 10;
  uint64_t seed = 0;
  int video_per_task = 0;        // the first K episodes of each task are rendered
  std::vector<int> video_tasks;  // only these tasks get videos (empty = every task)
  int video_size = 256;
  int jobs = 1;
  int embed_dim = 0;             // 0: the policy's default (policies::DefaultEmbedDim)
  bool layers = false;           // record per-layer features where the policy has them
  std::string policy_file;       // learned policies: this weights file, not the shipped one
  bool images = false;           // keep the camera images a learned policy sees (large)
  Shard shard;                   // only this shard's episodes
  std::string out;
  bool quiet = false;
};

struct CollectSummary {
  int episodes = 0;       // in the dataset after the run
  int collected = 0;      // collected by this run (the rest were already complete)
  int successes = 0;
  int videos = 0;
  double seconds = 0;
  RolloutTimes times;     // this run's episodes, summed over the workers
};

// Deterministic whatever `jobs` is: episode k of task t always gets the seed
// StreamKey(seed, "episode/<suite>/<task>", k) and the id t * episodes_per_task + k.
// Resumable: episodes already complete in `out` are skipped. Throws fdb::Error on bad config.
CollectSummary Collect(const CollectConfig& config);

// The tasks of a suite named by `ids` (all of them, in suite order, when empty); an unknown id
// is an fdb::Error that names the command, the suite and its tasks.
std::vector<const sim::Task*> SelectTasks(const std::vector<std::unique_ptr<sim::Task>>& all,
                                          const std::vector<int>& ids, const std::string& command,
                                          const std::string& suite);

// The seed of episode k of a task, as Collect assigns it.
uint64_t EpisodeSeed(uint64_t seed, const std::string& suite, const std::string& task, int k);

// `fdbench init-states`: samples `count` initial states per task of each suite from collection
// seed `seed` (state k = what Env::Reset samples for EpisodeSeed(seed, suite, task, k)) and
// writes them to out_dir/init_states/<suite>/<task>.json (sim/init_states.h), each file
// atomically. Returns the files written.
std::vector<std::string> WriteInitStates(const std::vector<std::string>& suites, int count,
                                         uint64_t seed, const std::string& out_dir);

// Per-task counts, success rate, lengths and dimensions of a dataset, as a text table.
void PrintInfo(const core::Dataset& ds, std::ostream& out);

}  // namespace fdb::bench
