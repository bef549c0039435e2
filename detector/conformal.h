// Thresholds that turn score curves into alarms (paper, appendix "Conformal Prediction";
// shared/reference/baselines.md): the functional conformal band, split conformal and a fixed
// threshold. All three produce a Band: u_t = mu_t + h * sigma_t, with t past the calibrated
// length using the last value (curves are padded by repeating their last score).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace fdb::detector {

struct Band {
  std::string method;        // "functional", "split", "fixed"
  double alpha = 0;          // significance level it was calibrated for (0 for fixed)
  std::vector<float> mu;     // per-window centre (one value for split / fixed)
  std::vector<float> sigma;  // per-window modulation (0 for split / fixed)
  double h = 0;              // band width multiplier; +inf = never alarms
  std::string warning;       // set when a documented fallback was taken
  double upper(size_t t) const {
    const size_t i = t < mu.size() ? t : mu.size() - 1;
    return double(mu[i]) + h * double(sigma[i]);
  }
  // alarm at window t: s_t >= u_t
  bool Alarm(size_t t, float s) const { return double(s) >= upper(t); }
};

// What to do when the calibration set is too small for alpha, i.e. the conformal order
// statistic ceil((n + 1)(1 - alpha)) exceeds n:
// - kThrow: fdb::Error naming n and alpha (the default);
// - kNeverAlarm: h = +inf (the exact conformal answer: no finite threshold has the guarantee),
//   with Band::warning set. The accuracy-timeliness sweep uses this for tiny alpha.
// - kLargest: h = the largest calibration statistic (k = n), with Band::warning set: a finite
//   threshold without the finite-sample guarantee at that alpha (reduced-scale presets use it,
//   and their tables count such bands).
enum class SmallCalibration { kThrow, kNeverAlarm, kLargest };

struct BandOptions {
  uint64_t seed = 0;     // the one shuffle before the 30 / 70 split
  double split = 0.3;    // share of curves for mu and sigma
  SmallCalibration small = SmallCalibration::kThrow;
};

// Pads curves to the longest one by repeating each curve's last value.
std::vector<std::vector<float>> PadCurves(const std::vector<std::vector<float>>& curves);

// Conformal order statistic k = ceil((n + 1)(1 - alpha)) (1-based), robust to rounding
// (0.8 * 25 is 20, not 21); at least 1.
int ConformalRank(int n, double alpha);

// Functional conformal band (one-sided, adaptive sigma) from calibration success curves.
// Quantile: the conservative order statistic (the k-th smallest of R_j, k = ConformalRank),
// not numpy's interpolated quantile, so that P(false alarm) <= alpha holds in finite samples.
// With a single curve it serves both for mu / sigma and for h.
Band FitFunctionalBand(const std::vector<std::vector<float>>& calib_success, double alpha,
                       const BandOptions& options = {});
// The same with an explicit split: mu and sigma from `a`, h from `b` (no shuffle).
Band FitFunctionalBandOnSplit(const std::vector<std::vector<float>>& a,
                              const std::vector<std::vector<float>>& b, double alpha,
                              SmallCalibration small = SmallCalibration::kThrow);
// Split conformal: one time-invariant threshold, the k-th smallest of max_t s_t over all
// calibration curves.
Band FitSplitConformal(const std::vector<std::vector<float>>& calib_success, double alpha,
                       SmallCalibration small = SmallCalibration::kThrow);
Band FixedBand(float threshold);

}  // namespace fdb::detector
