// Metrics the failure-detection field reports beside the paper's bACC / wACC / TWA (issue 19):
// threshold-free ranking quality of each episode's maximum score (ROC-AUC, PR-AUC, as SAFE
// reports them) and over prefixes of the episode (horizon AUROC, as FIPER reports it); when
// false alarms fire on successes; and intervals that tell a real difference from noise (Wilson
// for TPR / TNR, a bootstrap over episodes for bACC). Failures are the positive class.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "detector/conformal.h"

namespace fdb::detector {

struct Interval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};

// P(a positive scores above a negative), ties counted one half: the Mann-Whitney U statistic
// over n_pos * n_neg, computed from mid-ranks in O(n log n). NaN when a class is empty.
double Auroc(const std::vector<double>& positives, const std::vector<double>& negatives);

// Average precision, the step-wise area under the precision-recall curve: the sum over the
// distinct score thresholds (highest first) of (recall gained) x (precision there); tied
// scores form one threshold. NaN without positives.
double AveragePrecision(const std::vector<double>& positives, const std::vector<double>& negatives);

// The maximum of the first ceil(fraction * n) windows of a curve (at least one window).
double PrefixMax(const std::vector<float>& curve, double fraction);

// The Wilson score interval of a proportion p observed over n trials (z = 1.96 gives 95 %).
// {NaN, NaN} when n = 0.
Interval Wilson(double p, int n, double z = 1.959963984540054);

// The horizons of HorizonAuroc, as fractions of an episode's windows.
inline constexpr std::array<double, 4> kHorizons = {0.25, 0.5, 0.75, 1.0};

struct ThresholdFree {
  double auroc = 0, pr_auc = 0;            // of each episode's maximum score
  std::array<double, 4> horizon_auroc{};  // of the maximum over the first kHorizons windows
};
// Throws fdb::Error on a size mismatch or an empty curve.
ThresholdFree ThresholdFreeMetrics(const std::vector<std::vector<float>>& curves,
                                   const std::vector<bool>& failed);

// When false alarms fire: the first alarm's window / the episode's windows, over the
// successes that alarm (mean, sample sd; NaN when fewer than one / two).
struct AlarmTiming {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
};
AlarmTiming FalseAlarmTiming(const std::vector<std::vector<float>>& curves,
                             const std::vector<bool>& failed, const Band& band, int patience = 1);

// A percentile bootstrap interval of bACC (averaged over `bands`, one per alpha, as the tables
// average it): `resamples` draws of the episodes with replacement, within each class so that both
// stay present, from the seeded stream (seed, "bootstrap/bacc"). {NaN, NaN} when a class is
// empty. Throws fdb::Error on bad sizes, resamples < 1 or level outside (0, 1).
Interval BootstrapBacc(const std::vector<std::vector<float>>& curves, const std::vector<bool>& failed,
                       const std::vector<Band>& bands, int resamples = 1000, uint64_t seed = 0,
                       double level = 0.95, int patience = 1);

}  // namespace fdb::detector
