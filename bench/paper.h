// `fdbench paper` / `fdbench eval`: the paper's protocol end to end (issue 6). Collects (or
// reuses) the rollouts of each suite and policy, fits every method per split seed, and writes
// Tables 1, 2 and 3, the ablations, the latency and statistics tables, the figures, the score
// exports and the static HTML report. Every stage is cached on disk, so an interrupted run
// resumes where it stopped; a method that throws is recorded in its row and the run goes on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/experiment.h"
#include "bench/protocol.h"
#include "bench/score_files.h"
#include "bench/table.h"
#include "core/dataset.h"

namespace fdb::bench {

// Presets shrink counts and epochs, never the method.
struct Preset {
  std::string name;
  int episodes_per_task = 50;
  // VLABench's rollouts per task where not 0 (else episodes_per_task): its policy succeeds
  // less often, so its splits need more episodes for the same calibration successes
  int vlabench_episodes_per_task = 0;
  int seeds = 3;               // split seeds of Tables 1 and 2
  int epochs = 300, warmup = 50;  // Hide-and-Seek
  double baseline_epoch_scale = 1.0;  // learned baselines' epochs x this
  int ablation_seeds = 1;
  int ablation_epochs = 300, ablation_warmup = 50;
  // the LIBERO-10 datasets (0: openvla, 1: pi0) that the refitting ablations (backbone, loss,
  // labelling, window, onset proxy) run on; empty = both. The margin grid runs on pi0 and the
  // layers on openvla in every preset, as in the paper.
  std::vector<int> ablation_libero;
  bool tune = true;            // baselines: pick from each search space on seen tasks
  std::vector<float> margins_inter, margins_intra;  // the margin grid
  std::vector<int> windows;    // the window-size ablation
  std::vector<int> layers;     // the layer-wise ablation's layers (empty = every layer)
  int videos_per_task = 1;
  std::vector<int> video_tasks;  // tasks with rendered videos (empty = all)
  int embed_dim = 256;
  // the closed loop (issue 18): Hide-and-Seek and the strongest baseline of each family drive
  // takeover on fresh episodes (collection seed + 1) of these tasks (empty = all), along the
  // assistance curve's alphas
  int closed_loop_episodes = 10;
  std::vector<int> closed_loop_tasks;
  std::vector<double> closed_loop_alphas;
  // Table 3 (issue 17): the xArm's CUBE and KITCHEN suites on Bullet, this many rollouts per
  // task (the paper's 160 per suite at 40), 3 seen and 1 unseen task per split
  int xarm_episodes_per_task = 40;
};
Preset GetPreset(const std::string& name);  // tiny, quick, full; fdb::Error otherwise
std::vector<std::string> PresetNames();

struct PaperConfig {
  Preset preset;
  std::string run_dir = "runs/quick";  // datasets, caches, score exports (not committed)
  std::string results_dir = "results";  // tables/, figures/, videos/, index.html
  int jobs = 1;
  bool quiet = false;
  uint64_t seed = 0;                    // collection seed
  // "learned" (default): the behaviour-cloned openvla-bc, pi0-bc and pi05-bc
  // (docs/learned-policies.md); "standins": the competence stand-ins openvla, pi0 and pi05
  // (docs/policies.md)
  std::string policies = "learned";
  double checkpoint_seconds = 300;  // Hide-and-Seek fits checkpoint this often (a killed run resumes)
};
// The three (suite, policy) datasets of a paper run: LIBERO-10 with the OpenVLA and pi0
// stand-ins (learned or scripted), VLABench with the pi0.5 one; fdb::Error on another `policies`.
std::vector<std::pair<std::string, std::string>> PaperPolicies(const std::string& policies);

struct PaperSummary {
  double seconds = 0;
  int tables = 0, figures = 0, errors = 0;
};
PaperSummary RunPaper(const PaperConfig& config);

// `fdbench eval --data DIR`: the protocol on one existing dataset (simulated or converted from
// real rollouts): every method, `seeds` split seeds, one table (results_dir/tables/) and the
// score exports (run_dir/scores/).
struct EvalConfig {
  std::string data;
  // the engine shift: fit on `data`'s training and calibration episodes, evaluate on this
  // dataset's rollouts of the same tasks (another engine or robot); "" = on `data` itself
  std::string eval_data;
  Preset preset;
  std::optional<ProtocolConfig> protocol;  // seen / unseen counts (default 7 / 3 for 10 tasks)
  std::vector<std::string> methods;        // empty = Hide-and-Seek and every baseline; {"none"} = only `scores`
  std::vector<std::string> scores;         // outside methods' score files (bench/score_files.h)
  std::string hns_preset;  // "" = from the dataset's policy (openvla-libero, pi0-libero, pi05-vlabench, else default)
  std::string run_dir = "runs/eval";
  std::string results_dir = "runs/eval/results";
  int jobs = 1;
  bool quiet = false;
  double checkpoint_seconds = 300;
};
PaperSummary RunEval(const EvalConfig& config);

// The pieces of RunEval for scores computed elsewhere (the Python module's splits() and
// evaluate(); docs/python.md), with the same code and so the same numbers as
// `fdbench eval --methods none --scores FILE`. `episodes` need only their manifest fields (id,
// task, success, length, onset_step): no arrays are read.
// - the split seeds 0..seeds-1 of the protocol on the dataset (the task counts RunEval uses:
//   `protocol`, else 7 seen + 3 unseen of 10 tasks, else an error asking for them);
std::vector<Split> EvalSplits(const core::Dataset& ds, const std::vector<const core::Episode*>& episodes, int seeds,
                              const std::optional<ProtocolConfig>& protocol = std::nullopt);
// The name tables show for a method ("Hide-and-Seek (ours)", "k-NN (cosine)", ...).
std::string MethodDisplayName(const std::string& method);

// - Hide-and-Seek's preset for the dataset's policy (openvla-libero, pi0-libero, pi05-vlabench,
//   default), and the window every method scores (that preset's, or `hns_preset`'s);
std::string DefaultHnsPreset(const core::DatasetInfo& info);
int EvalWindow(const core::DatasetInfo& info, const std::string& hns_preset = "");
// - every split's SplitResult per method and the tables RunEval publishes (benchmark_stats,
//   eval_<name>, field_metrics, rate_intervals, horizon_auroc, ablation_patience), in memory.
struct OutsideEvaluation {
  std::vector<std::vector<SplitResult>> results;  // [method][split]
  std::vector<Table> tables;
};
OutsideEvaluation EvaluateOutside(const core::Dataset& ds, const std::vector<const core::Episode*>& episodes,
                                  const std::vector<Split>& splits, std::vector<OutsideMethod> methods, const Preset& p,
                                  const std::string& hns_preset = "");

// One "fit" work item of an MPI run (bench/cluster.h), on a rank other than 0: loads the dataset
// the item names (once per rank), checks that it is the data rank 0 saw, and runs the RunMethod
// call into the run's cache with `jobs` threads. A method's own failure is recorded by RunMethod
// as in one process (not cached, so rank 0 meets and reports it); fdb::Error is for a dataset
// this rank cannot load or that is not rank 0's data.
void RunFitItem(const nlohmann::json& spec, int jobs);

}  // namespace fdb::bench
