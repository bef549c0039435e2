// `fdbench plan --run RUN_DIR --nodes 1,2,8,32,128` (issue 20, "Measured"): what a cluster
// would buy for a finished (or partly finished) paper run. Every cached method fit of the run
// is a work item with its recorded fit + score seconds (RUN_DIR/cache/<dataset>/*.json), and so
// is each episode of a paper run's closed-loop stages (RUN_DIR/closed_loop/<dataset>/episodes/
// ep_<id>.json, as the MPI pipeline hands them out) with the stage's preparation from its stamp
// (paper_stage.json; a stage whose records predate their seconds is one item of the stamp's); the
// predicted makespan on K nodes of this machine's size is that of longest-processing-time-first
// list scheduling (each node runs one item at a time with its own threads, as a rank of the
// MPI pipeline would), beside the lower bound max(longest item, total / K). Collection is not
// in the cache and dependencies between items (tuning before the main fits) are ignored, so the
// figures are for the methods' part of the run.
#pragma once

#include <string>
#include <vector>

namespace fdb::bench {

struct PlanItem {
  std::string dataset, label, method;
  int layer = -1;
  unsigned long long split_seed = 0;
  double seconds = 0;  // fit + score
};

// Reads every cache entry under run_dir/cache; throws fdb::Error naming a missing folder or a
// corrupt entry.
std::vector<PlanItem> ReadPlanItems(const std::string& run_dir);

// Longest processing time first on `nodes` identical nodes: the makespan.
double LptMakespan(std::vector<double> seconds, int nodes);

struct PlanRow {
  int nodes = 1;
  double makespan = 0, lower_bound = 0;
};
struct Plan {
  int items = 0;
  double total = 0;
  PlanItem longest;
  std::vector<PlanRow> rows;
};
Plan MakePlan(const std::vector<PlanItem>& items, const std::vector<int>& nodes);

}  // namespace fdb::bench
