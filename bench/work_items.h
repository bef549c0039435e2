// The work items of an MPI run (bench/cluster.h) that are not method fits: collection shards,
// and the loop of the ranks other than 0. docs/cluster.md says what runs where.
#pragma once

#include <nlohmann/json.hpp>

#include "bench/collect.h"

namespace fdb::bench {

// A config that travels to another rank, written and read through its one list of fields
// (STYLE.md 9): `fields(c, v)` calls v(key, member) for each member; ToSpec writes them, FromSpec
// reads every one back (a missing key is a json error naming it).
template <class C, class F>
nlohmann::json ToSpec(const C& c, F&& fields) {
  nlohmann::json j = nlohmann::json::object();
  fields(c, [&](const char* key, const auto& value) { j[key] = value; });
  return j;
}
template <class C, class F>
void FromSpec(const nlohmann::json& j, C& c, F&& fields) {
  fields(c, [&](const char* key, auto& value) { j.at(key).get_to(value); });
}

// `fdbench collect` and the paper's rollouts under MPI: the collection as N = max(8, 2 x ranks)
// shards (bench/merge.h's assignment, id % N), handed out over the ranks; each is collected into
// OUT.shards/I-of-N (a killed run resumes them), then all are merged into OUT and the shard
// folders removed. The merged episodes are the bytes one process writes. In one process, for a
// collection that is itself a shard, or when OUT exists already (a run to resume): Collect.
CollectSummary CollectOverRanks(const CollectConfig& config);

// Ranks > 0: run rank 0's work items ("fit": bench/paper.h; "closed-loop-episodes":
// bench/closed_loop.h; "collect": one shard)
// with `jobs` threads each until rank 0 says stop. Returns the exit code.
int ServeWorkItems(int jobs);

}  // namespace fdb::bench
