// Detection metrics over score curves (paper, appendix "Evaluation Metrics"). Failures are
// positives. A failure is detected (true positive) when some window alarms; a success with no
// alarm is a true negative. Plain functions over curves + labels, so every method shares them.
#pragma once

#include <functional>
#include <vector>

#include "detector/conformal.h"

namespace fdb::detector {

// Index of the first window with s_t >= u_t, or -1. With patience k > 1 an alarm needs k
// consecutive exceedances and comes at the k-th of them (k = 1: the paper's rule).
int FirstAlarm(const std::vector<float>& scores, const Band& band, int patience = 1);

struct Metrics {
  double tpr = 0, tnr = 0;  // NaN when there are no failures / no successes
  double bacc = 0;          // (TPR + TNR) / 2
  double wacc = 0;          // beta TNR + (1 - beta) TPR, beta = share of successes
  double twa = 0;           // 1/2 (sum_TP (1 - t_i / T_i) / |P| + |TN| / |N|)
  // detection time t_i / T_i = first alarm index (0-based) / the episode's number of windows
  double detection_time = 0;      // mean over true positives (NaN when there are none)
  double detection_time_all = 0;  // mean over all failures, undetected ones count 1.0
  // the paper's Delta t: first alarm window - onset window, mean over detected failures whose
  // onset is known (NaN when none); negative = alarm before the onset
  double lag = 0;
  int positives = 0, negatives = 0, true_positives = 0, true_negatives = 0, lag_count = 0;
};

// failed[i]: episode i is a failure. onset_windows (optional, same size): onset window index
// of each failure, -1 when unknown. patience: FirstAlarm's. Throws fdb::Error on size
// mismatches, empty curves or patience < 1.
Metrics Evaluate(const std::vector<std::vector<float>>& scores, const std::vector<bool>& failed,
                 const Band& band, const std::vector<int>& onset_windows = {}, int patience = 1);

// Mean of each rate (NaN-aware: NaN entries are skipped). positives / negatives are those of
// the first entry (the same eval set); the per-entry counts true_positives, true_negatives and
// lag_count are left 0: the averaged tpr / tnr are their rates.
Metrics Average(const std::vector<Metrics>& ms);

using BandFitter = std::function<Band(const std::vector<std::vector<float>>& calib, double alpha)>;
// The functional band with the never-alarm fallback for alpha too small (used by the sweep).
BandFitter FunctionalBandFitter(uint64_t seed = 0);

struct TradeoffPoint {
  double alpha = 0;
  Metrics metrics;
};
std::vector<double> AlphaGrid();                    // 0.01, 0.02, ..., 1.00
std::vector<double> ReportAlphas();                 // 0.15, 0.20, 0.25
// Fits a band on calib for every alpha and evaluates the eval curves.
std::vector<TradeoffPoint> TradeoffCurve(const std::vector<std::vector<float>>& calib,
                                         const std::vector<std::vector<float>>& eval,
                                         const std::vector<bool>& failed, const BandFitter& fit,
                                         const std::vector<double>& alphas = AlphaGrid(),
                                         const std::vector<int>& onset_windows = {});
// Average of the metrics over alphas (the paper's main-table number for ReportAlphas()).
Metrics AverageOverAlphas(const std::vector<std::vector<float>>& calib,
                          const std::vector<std::vector<float>>& eval,
                          const std::vector<bool>& failed, const BandFitter& fit,
                          const std::vector<double>& alphas = ReportAlphas(),
                          const std::vector<int>& onset_windows = {});

}  // namespace fdb::detector
