// Sharded collection and `fdbench merge` (docs/cluster.md): `fdbench collect --shard I/N` keeps
// only the episodes whose id is I modulo N (ids are task * episodes_per_task + k, so every shard
// gets about 1/N of every task's episodes: balanced across tasks of different cost, and fixed
// whatever the number of jobs or machines); Merge puts shard folders back into one dataset whose
// episode folders, videos and manifest are the bytes an unsharded collection with the same seed
// writes (the manifest's provenance apart: it says when and how the data was made).
#pragma once

#include <string>
#include <vector>

#include "bench/collect.h"
#include "core/dataset.h"

namespace fdb::bench {

// What a collection promised to hold, from its manifest's provenance (collect records
// episodes_per_task, task_ids and, when sharded, shard): the ids expected and those missing,
// with the shard (of shard_count) each missing one belongs to. `known` is false for datasets
// that do not record it (older collections, converted data, demonstrations).
struct Completeness {
  bool known = false;
  int shard_count = 1;
  std::vector<int> expected, missing;
};
Completeness CheckCompleteness(const core::Dataset& ds);

struct MergeConfig {
  std::vector<std::string> inputs;  // shard dataset folders
  std::string out;                  // created, or an earlier merge's folder to add to
  bool quiet = false;
};

struct MergeSummary {
  int added = 0;       // episodes written by this run
  int duplicates = 0;  // byte-identical episodes found in more than one input (or already in out)
  int episodes = 0;    // in out afterwards
  Completeness completeness;
};

// Checks every input before anything is written: the same suite, policy, dimensions, tasks,
// cameras, collection seed, episodes per task, task selection, shard count, fdbench version and
// policy weights; an episode id present in two places must have identical manifest entries and
// bytes (else the error names both folders and the episode). Then copies the episodes into out
// through core::DatasetWriter (crash-safe; a rerun after a kill resumes). Throws fdb::Error.
MergeSummary Merge(const MergeConfig& config);

}  // namespace fdb::bench
