#include "detector/field_metrics.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/random.h"
#include "detector/metrics.h"

namespace fdb::detector {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

void CheckSizes(const std::vector<std::vector<float>>& curves, const std::vector<bool>& failed,
                const char* what) {
  if (curves.size() != failed.size())
    throw Error(std::string(what) + ": " + std::to_string(curves.size()) + " score curves but " +
                std::to_string(failed.size()) + " labels");
  for (size_t i = 0; i < curves.size(); ++i)
    if (curves[i].empty()) throw Error(std::string(what) + ": score curve " + std::to_string(i) + " is empty");
}

// (score, is positive), highest score first
std::vector<std::pair<double, bool>> Ranked(const std::vector<double>& pos, const std::vector<double>& neg) {
  std::vector<std::pair<double, bool>> all;
  all.reserve(pos.size() + neg.size());
  for (double v : pos) all.push_back({v, true});
  for (double v : neg) all.push_back({v, false});
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return all;
}

// linear interpolation between order statistics (sorted values)
double Quantile(const std::vector<double>& sorted, double q) {
  const double h = q * double(sorted.size() - 1);
  const size_t lo = size_t(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - double(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

double Auroc(const std::vector<double>& positives, const std::vector<double>& negatives) {
  if (positives.empty() || negatives.empty()) return kNan;
  auto all = Ranked(positives, negatives);
  std::reverse(all.begin(), all.end());  // ascending: rank 1 = lowest
  double rank_sum = 0;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    while (j < all.size() && all[j].first == all[i].first) ++j;
    const double mid_rank = 0.5 * double(i + 1 + j);  // mean of ranks i+1 .. j
    for (size_t k = i; k < j; ++k)
      if (all[k].second) rank_sum += mid_rank;
    i = j;
  }
  const double np = double(positives.size()), nn = double(negatives.size());
  return (rank_sum - np * (np + 1) / 2) / (np * nn);
}

double AveragePrecision(const std::vector<double>& positives, const std::vector<double>& negatives) {
  if (positives.empty()) return kNan;
  const auto all = Ranked(positives, negatives);
  double ap = 0, tp = 0, fp = 0;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    double gained = 0;
    while (j < all.size() && all[j].first == all[i].first) {
      (all[j].second ? gained : fp) += 1;
      ++j;
    }
    tp += gained;
    if (gained > 0) ap += gained / double(positives.size()) * tp / (tp + fp);
    i = j;
  }
  return ap;
}

double PrefixMax(const std::vector<float>& curve, double fraction) {
  if (curve.empty()) throw Error("PrefixMax: empty score curve");
  const double n = double(curve.size());
  const size_t m = size_t(std::clamp(std::ceil(fraction * n - 1e-9), 1.0, n));
  return *std::max_element(curve.begin(), curve.begin() + long(m));
}

Interval Wilson(double p, int n, double z) {
  if (n <= 0 || !std::isfinite(p)) return {};
  const double z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z / (1 + z2n) * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

ThresholdFree ThresholdFreeMetrics(const std::vector<std::vector<float>>& curves,
                                   const std::vector<bool>& failed) {
  CheckSizes(curves, failed, "ThresholdFreeMetrics");
  ThresholdFree out;
  for (size_t h = 0; h < kHorizons.size(); ++h) {
    std::vector<double> pos, neg;
    for (size_t i = 0; i < curves.size(); ++i)
      (failed[i] ? pos : neg).push_back(PrefixMax(curves[i], kHorizons[h]));
    out.horizon_auroc[h] = Auroc(pos, neg);
    if (kHorizons[h] == 1.0) {
      out.auroc = out.horizon_auroc[h];
      out.pr_auc = AveragePrecision(pos, neg);
    }
  }
  return out;
}

AlarmTiming FalseAlarmTiming(const std::vector<std::vector<float>>& curves,
                             const std::vector<bool>& failed, const Band& band, int patience) {
  CheckSizes(curves, failed, "FalseAlarmTiming");
  std::vector<double> t;
  for (size_t i = 0; i < curves.size(); ++i) {
    if (failed[i]) continue;
    const int k = FirstAlarm(curves[i], band, patience);
    if (k >= 0) t.push_back(double(k) / double(curves[i].size()));
  }
  AlarmTiming a;
  a.n = int(t.size());
  if (t.empty()) return a;
  double sum = 0;
  for (double v : t) sum += v;
  a.mean = sum / double(t.size());
  if (t.size() >= 2) {
    double ss = 0;
    for (double v : t) ss += (v - a.mean) * (v - a.mean);
    a.sd = std::sqrt(ss / double(t.size() - 1));
  }
  return a;
}

Interval BootstrapBacc(const std::vector<std::vector<float>>& curves, const std::vector<bool>& failed,
                       const std::vector<Band>& bands, int resamples, uint64_t seed, double level,
                       int patience) {
  CheckSizes(curves, failed, "BootstrapBacc");
  if (resamples < 1) throw Error("BootstrapBacc: resamples must be >= 1");
  if (!(level > 0 && level < 1)) throw Error("BootstrapBacc: level must be in (0, 1)");
  if (bands.empty()) throw Error("BootstrapBacc: no bands");
  // per class, per band: does the episode alarm?
  std::vector<std::vector<char>> pos, neg;  // [episode][band]
  for (size_t i = 0; i < curves.size(); ++i) {
    std::vector<char> alarms;
    for (const Band& b : bands) alarms.push_back(FirstAlarm(curves[i], b, patience) >= 0);
    (failed[i] ? pos : neg).push_back(std::move(alarms));
  }
  if (pos.empty() || neg.empty()) return {};
  core::Rng rng(seed, "bootstrap/bacc");
  std::vector<double> stats;
  stats.reserve(size_t(resamples));
  const int nb = int(bands.size()), np = int(pos.size()), nn = int(neg.size());
  std::vector<int> tp(static_cast<size_t>(nb)), tn(static_cast<size_t>(nb));
  for (int r = 0; r < resamples; ++r) {
    std::fill(tp.begin(), tp.end(), 0);
    std::fill(tn.begin(), tn.end(), 0);
    for (int k = 0; k < np; ++k) {
      const auto& a = pos[size_t(rng.UniformInt(0, np - 1))];
      for (int b = 0; b < nb; ++b) tp[size_t(b)] += a[size_t(b)];
    }
    for (int k = 0; k < nn; ++k) {
      const auto& a = neg[size_t(rng.UniformInt(0, nn - 1))];
      for (int b = 0; b < nb; ++b) tn[size_t(b)] += !a[size_t(b)];
    }
    double bacc = 0;
    for (int b = 0; b < nb; ++b) bacc += 0.5 * (double(tp[size_t(b)]) / np + double(tn[size_t(b)]) / nn);
    stats.push_back(bacc / nb);
  }
  std::sort(stats.begin(), stats.end());
  return {Quantile(stats, (1 - level) / 2), Quantile(stats, 1 - (1 - level) / 2)};
}

}  // namespace fdb::detector
