#include "detector/conformal.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/random.h"

namespace fdb::detector {

namespace {
void CheckCurves(const std::vector<std::vector<float>>& curves, double alpha, const char* what) {
  if (curves.empty()) throw Error(std::string(what) + ": empty calibration set (no success curves)");
  if (!(alpha > 0 && alpha <= 1)) throw Error(std::string(what) + ": alpha must be in (0, 1], got " + std::to_string(alpha));
  for (size_t i = 0; i < curves.size(); ++i) {
    if (curves[i].empty()) throw Error(std::string(what) + ": calibration curve " + std::to_string(i) + " is empty");
    for (float v : curves[i])
      if (!std::isfinite(v)) throw Error(std::string(what) + ": calibration curve " + std::to_string(i) + " has a non-finite score");
  }
}

// k-th smallest (1-based) or the small-calibration fallback
double OrderStatistic(std::vector<double> r, double alpha, SmallCalibration small, const char* what,
                      std::string* warning) {
  const int n = int(r.size());
  int k = ConformalRank(n, alpha);
  if (k > n) {
    const std::string msg = std::string(what) + ": calibration set too small for alpha = " +
                            std::to_string(alpha) + " (" + std::to_string(n) +
                            " curves; need at least " +
                            std::to_string(int(std::ceil(1.0 / alpha - 1 - 1e-9))) + ")";
    if (small == SmallCalibration::kThrow) throw Error(msg);
    if (small == SmallCalibration::kNeverAlarm) {
      *warning = msg + "; band never alarms";
      return std::numeric_limits<double>::infinity();
    }
    *warning = msg + "; threshold at the largest calibration value (no conformal guarantee)";
    k = n;
  }
  std::nth_element(r.begin(), r.begin() + (k - 1), r.end());
  return r[size_t(k - 1)];
}
}  // namespace

std::vector<std::vector<float>> PadCurves(const std::vector<std::vector<float>>& curves) {
  size_t len = 0;
  for (const auto& c : curves) len = std::max(len, c.size());
  std::vector<std::vector<float>> out = curves;
  for (auto& c : out) {
    FDB_CHECK(!c.empty());
    c.resize(len, c.back());
  }
  return out;
}

int ConformalRank(int n, double alpha) {
  return std::max(1, int(std::ceil((n + 1) * (1.0 - alpha) - 1e-9)));
}

Band FitFunctionalBand(const std::vector<std::vector<float>>& calib, double alpha,
                       const BandOptions& options) {
  CheckCurves(calib, alpha, "functional conformal band");
  const int n = int(calib.size());
  // one shuffle, then the first 30 % for mu / sigma and the rest for h
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  core::Rng rng(options.seed, "functional-band");
  for (int i = n - 1; i > 0; --i) std::swap(order[size_t(i)], order[size_t(rng.UniformInt(0, i))]);
  const int n1 = n == 1 ? 1 : std::clamp(int(options.split * n), 1, n - 1);
  std::vector<std::vector<float>> a, b;
  for (int i = 0; i < n; ++i) (i < n1 ? a : b).push_back(calib[size_t(order[size_t(i)])]);
  if (n == 1) b = a;  // a single curve serves both roles
  return FitFunctionalBandOnSplit(a, b, alpha, options.small);
}

Band FitFunctionalBandOnSplit(const std::vector<std::vector<float>>& a_in,
                              const std::vector<std::vector<float>>& b_in, double alpha,
                              SmallCalibration small) {
  CheckCurves(a_in, alpha, "functional conformal band");
  CheckCurves(b_in, alpha, "functional conformal band");
  // pad every curve to the longest one (of both parts) by repeating its last value
  std::vector<std::vector<float>> all = a_in;
  all.insert(all.end(), b_in.begin(), b_in.end());
  all = PadCurves(all);
  const std::vector<std::vector<float>> a(all.begin(), all.begin() + std::ptrdiff_t(a_in.size()));
  const std::vector<std::vector<float>> b(all.begin() + std::ptrdiff_t(a_in.size()), all.end());
  const size_t L = all[0].size();
  Band band;
  band.method = "functional";
  band.alpha = alpha;
  std::vector<double> mu(L, 0.0);
  for (const auto& c : a)
    for (size_t t = 0; t < L; ++t) mu[t] += c[t];
  for (size_t t = 0; t < L; ++t) mu[t] /= double(a.size());
  // adaptive sigma: curves whose sup residual is within the conformal order statistic
  std::vector<double> sup(a.size(), 0.0);
  for (size_t j = 0; j < a.size(); ++j)
    for (size_t t = 0; t < L; ++t) sup[j] = std::max(sup[j], std::abs(a[j][t] - mu[t]));
  const int k = ConformalRank(int(a.size()), alpha);
  double gamma = std::numeric_limits<double>::infinity();
  if (k <= int(a.size())) {
    auto s = sup;
    std::nth_element(s.begin(), s.begin() + (k - 1), s.end());
    gamma = s[size_t(k - 1)];
  }
  std::vector<double> sigma(L, 0.0);
  for (size_t j = 0; j < a.size(); ++j) {
    if (sup[j] > gamma) continue;
    for (size_t t = 0; t < L; ++t) sigma[t] = std::max(sigma[t], std::abs(a[j][t] - mu[t]));
  }
  band.mu.resize(L);
  band.sigma.resize(L);
  for (size_t t = 0; t < L; ++t) {
    band.mu[t] = float(mu[t]);
    band.sigma[t] = float(sigma[t] + 1e-8);
  }
  // one-sided scores on the calibration part
  std::vector<double> r;
  for (const auto& c : b) {
    double m = -std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < L; ++t) m = std::max(m, (double(c[t]) - band.mu[t]) / double(band.sigma[t]));
    r.push_back(m);
  }
  band.h = OrderStatistic(r, alpha, small, "functional conformal band", &band.warning);
  return band;
}

Band FitSplitConformal(const std::vector<std::vector<float>>& calib, double alpha, SmallCalibration small) {
  CheckCurves(calib, alpha, "split conformal threshold");
  std::vector<double> r;
  for (const auto& c : calib) r.push_back(*std::max_element(c.begin(), c.end()));
  Band band;
  band.method = "split";
  band.alpha = alpha;
  band.sigma = {0.f};
  const double q = OrderStatistic(r, alpha, small, "split conformal threshold", &band.warning);
  if (std::isinf(q)) {
    band.mu = {0.f};
    band.sigma = {1.f};
    band.h = q;
  } else {
    band.mu = {float(q)};
  }
  return band;
}

Band FixedBand(float threshold) {
  if (!std::isfinite(threshold)) throw Error("fixed threshold must be finite");
  Band band;
  band.method = "fixed";
  band.mu = {threshold};
  band.sigma = {0.f};
  return band;
}

}  // namespace fdb::detector
