// The experiment engine of the protocol (issue 6): fit one method on a split's training
// episodes, score every episode of the dataset, cache the curves on disk keyed by everything
// that determines them, and turn curves into metrics under a thresholding rule. Tables, figures
// and the report are built from ScoreSets, so one cached fit serves every table that needs it.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/protocol.h"
#include "core/episode.h"
#include "detector/conformal.h"
#include "detector/field_metrics.h"
#include "detector/metrics.h"

namespace fdb::bench {

// One row's method: "hide-and-seek" (config = HnsConfig JSON) or a baseline registry name
// (config = its JSON config; null = defaults).
struct MethodRun {
  std::string label;  // shown in tables, e.g. "Hide-and-Seek (ours)", "GRU", "w = 8"
  std::string method;
  nlohmann::json config;
  int layer = -1;     // >= 0: embeddings replaced by layers[:, layer, :] (layer-wise ablation)
};

// The scores of every episode of the dataset after fitting on one split's training set.
struct ScoreSet {
  std::string label, method;
  nlohmann::json config;
  int layer = -1;
  uint64_t split_seed = 0;
  int window = 1;
  std::vector<std::vector<float>> curves;  // per episode (dataset order); empty on error / skip
  double fit_seconds = 0;
  double score_seconds = 0;  // scoring every episode, single call per episode
  int64_t scored_steps = 0;
  std::string skipped;  // not applicable to this dataset: the reason
  std::string error;    // the method threw: its message
  std::string model_path;  // hide-and-seek: the saved detector (for the Monitor latency)
  bool ok() const { return skipped.empty() && error.empty(); }
};

struct RunContext {
  std::string cache_dir;    // where fitted curves (and detectors) are cached; "" = no cache
  std::string dataset_key;  // identifies the dataset's content (DatasetKey)
  int window = 4;           // every method scores the same windows
  int threads = 1;
  bool quiet = true;
  double checkpoint_seconds = 300;  // a Hide-and-Seek fit's training checkpoints, this often
};

// A key for the dataset's content: suite, policy, dims and every episode's id, seed, label
// and length.
std::string DatasetKey(const std::vector<const core::Episode*>& episodes, const std::string& suite,
                       const std::string& policy);

// Fits `run` on split.train and scores every episode. A method that throws fdb::Error (or any
// std::exception) is recorded in ScoreSet::error; a method that does not apply, in skipped.
// Cached: a later call with the same key loads the curves instead of refitting.
ScoreSet RunMethod(const MethodRun& run, const std::vector<const core::Episode*>& episodes,
                   const Split& split, const RunContext& ctx);

// Where RunMethod(run, episodes, split, ctx) keeps its result: the cache entry's path without
// extension ("" without a cache), and whether that entry is complete (or the method does not
// apply, so that there is nothing to compute). Work items of a run over several processes
// (bench/cluster.h) are the calls that are not finished yet.
std::string CacheEntry(const MethodRun& run, const Split& split, const std::vector<const core::Episode*>& episodes,
                       const RunContext& ctx);
bool Finished(const MethodRun& run, const Split& split, const std::vector<const core::Episode*>& episodes,
              const RunContext& ctx);

enum class Threshold { kFunctional, kSplit, kFixed };

// The scale bands are built on. kProbability: the scores as they are. kLogit: logit(s) with s
// clamped to [kLogitClamp, 1 - kLogitClamp] (|logit| <= 13.8), for scores in [0, 1] that
// saturate: a score stuck at 0 on every calibration success gives a band of width near zero
// on the probability scale, so any success scoring 0.02 alarms; on the logit scale 0.02 lies
// 9 units above 1e-6, 5 above 1e-4 (docs/detector.md). Values outside [0, 1] are clamped too, so the
// option is for probability-valued scores only.
enum class ScoreScale { kProbability, kLogit };
inline constexpr double kLogitClamp = 1e-6;
// the ScoreSet with every score mapped to the scale
ScoreSet OnScale(const ScoreSet& s, ScoreScale scale);
const char* ThresholdName(Threshold t);

struct EvalOptions {
  Threshold threshold = Threshold::kFunctional;
  ScoreScale scale = ScoreScale::kProbability;
  float fixed = 0.5f;  // a fixed threshold is on the probability scale, whatever `scale` is
  std::vector<double> alphas = detector::ReportAlphas();
  uint64_t band_seed = 0;
  // calibration sets too small for an alpha's conformal rank: threshold at the largest value
  // (counted in SplitResult::fallbacks; reduced presets hit this, paper-scale runs rarely)
  detector::SmallCalibration small = detector::SmallCalibration::kLargest;
  // an alarm needs this many consecutive exceedances (1 = the paper's rule)
  int patience = 1;
  // the field's extra metrics (SplitResult::seen_field / unseen_field); the bootstrap costs
  // about a millisecond per split
  bool field_metrics = true;
  int bootstrap_resamples = 1000;
};

// The metrics the field reports beside the paper's (detector/field_metrics.h), for one
// evaluation set: threshold-free AUROC / PR-AUC / horizon AUROC of the score curves; Wilson
// intervals of the alpha-averaged TPR and TNR (over the set's failures / successes); a bootstrap
// interval of the alpha-averaged bACC (the bands held fixed, episodes resampled within each
// class, seeded by the split seed); the false alarms' normalised times, pooled over the alphas.
struct FieldResult {
  detector::ThresholdFree threshold_free;
  detector::Interval tpr_ci, tnr_ci, bacc_ci;
  detector::AlarmTiming false_alarms;
};

// Metrics of one ScoreSet on the split: seen (band from calibration successes) and unseen
// (band from eval-seen successes), averaged over the alphas. `fallbacks` counts the (split,
// alpha) pairs whose calibration set was too small for the conformal rank (Band::warning).
struct SplitResult {
  detector::Metrics seen, unseen;
  FieldResult seen_field, unseen_field;  // when EvalOptions::field_metrics
  int fallbacks = 0;
};
SplitResult Evaluate(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
                     const Split& split, const EvalOptions& options = {});

// The band a split uses for its seen ("seen") or unseen ("unseen") evaluation at one alpha.
detector::Band FitBand(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
                       const Split& split, bool unseen, double alpha, const EvalOptions& options = {});

// The accuracy-timeliness curve over detector::AlphaGrid() on the unseen split.
std::vector<detector::TradeoffPoint> UnseenTradeoff(const ScoreSet& s,
                                                    const std::vector<const core::Episode*>& episodes,
                                                    const Split& split);

// Mean and sample standard deviation (NaN entries skipped; sd NaN with fewer than 2 values).
struct MeanSd {
  double mean = 0, sd = 0;
  int n = 0;
};
MeanSd Summarize(const std::vector<double>& values);

// Writes the per-episode curves, the bands (seen / unseen, every report alpha) and the alarm
// windows of one ScoreSet: DIR/STEM.npy (float32 [E, Nmax], padded by repeating the last
// score), DIR/STEM.json (docs/scores-format.md).
void ExportScores(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
                  const Split& split, const std::string& dir, const std::string& stem);

// Onset window of a failed episode (onset_step / window), -1 when unknown or a success.
int OnsetWindow(const core::Episode& e, int window);

}  // namespace fdb::bench
