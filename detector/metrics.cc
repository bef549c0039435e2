#include "detector/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace fdb::detector {

int FirstAlarm(const std::vector<float>& s, const Band& band, int patience) {
  int run = 0;
  for (size_t t = 0; t < s.size(); ++t) {
    run = band.Alarm(t, s[t]) ? run + 1 : 0;
    if (run >= std::max(patience, 1)) return int(t);
  }
  return -1;
}

Metrics Evaluate(const std::vector<std::vector<float>>& scores, const std::vector<bool>& failed,
                 const Band& band, const std::vector<int>& onsets, int patience) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (patience < 1) throw Error("metrics: patience must be >= 1, not " + std::to_string(patience));
  if (scores.size() != failed.size())
    throw Error("metrics: " + std::to_string(scores.size()) + " score curves but " +
                std::to_string(failed.size()) + " labels");
  if (!onsets.empty() && onsets.size() != scores.size())
    throw Error("metrics: onset list has " + std::to_string(onsets.size()) + " entries for " +
                std::to_string(scores.size()) + " curves");
  if (band.mu.empty() || band.sigma.size() != band.mu.size()) throw Error("metrics: band is empty");
  Metrics m;
  double time_tp = 0, lag = 0;
  for (size_t i = 0; i < scores.size(); ++i) {
    if (scores[i].empty()) throw Error("metrics: score curve " + std::to_string(i) + " is empty");
    const int k = FirstAlarm(scores[i], band, patience);
    if (failed[i]) {
      ++m.positives;
      if (k >= 0) {
        ++m.true_positives;
        time_tp += double(k) / double(scores[i].size());
        if (!onsets.empty() && onsets[i] >= 0) {
          lag += k - onsets[i];
          ++m.lag_count;
        }
      }
    } else {
      ++m.negatives;
      if (k < 0) ++m.true_negatives;
    }
  }
  m.tpr = m.positives ? double(m.true_positives) / m.positives : nan;
  m.tnr = m.negatives ? double(m.true_negatives) / m.negatives : nan;
  m.bacc = 0.5 * (m.tpr + m.tnr);
  const double beta = double(m.negatives) / double(m.positives + m.negatives);
  m.wacc = beta * (m.negatives ? m.tnr : 0) + (1 - beta) * (m.positives ? m.tpr : 0);
  m.twa = m.positives ? 0.5 * ((double(m.true_positives) - time_tp) / m.positives + m.tnr) : nan;
  m.detection_time = m.true_positives ? time_tp / m.true_positives : nan;
  m.detection_time_all =
      m.positives ? (time_tp + double(m.positives - m.true_positives)) / m.positives : nan;
  m.lag = m.lag_count ? lag / m.lag_count : nan;
  return m;
}

Metrics Average(const std::vector<Metrics>& ms) {
  Metrics out;
  auto avg = [&](double Metrics::*f) {
    double s = 0;
    int n = 0;
    for (const auto& m : ms)
      if (!std::isnan(m.*f)) {
        s += m.*f;
        ++n;
      }
    out.*f = n ? s / n : std::numeric_limits<double>::quiet_NaN();
  };
  for (auto f : {&Metrics::tpr, &Metrics::tnr, &Metrics::bacc, &Metrics::wacc, &Metrics::twa,
                 &Metrics::detection_time, &Metrics::detection_time_all, &Metrics::lag})
    avg(f);
  if (!ms.empty()) {
    out.positives = ms[0].positives;
    out.negatives = ms[0].negatives;
  }
  return out;
}

BandFitter FunctionalBandFitter(uint64_t seed) {
  return [seed](const std::vector<std::vector<float>>& calib, double alpha) {
    BandOptions o;
    o.seed = seed;
    o.small = SmallCalibration::kNeverAlarm;
    return FitFunctionalBand(calib, alpha, o);
  };
}

std::vector<double> AlphaGrid() {
  std::vector<double> a;
  for (int i = 1; i <= 100; ++i) a.push_back(i / 100.0);
  return a;
}

std::vector<double> ReportAlphas() { return {0.15, 0.20, 0.25}; }

std::vector<TradeoffPoint> TradeoffCurve(const std::vector<std::vector<float>>& calib,
                                         const std::vector<std::vector<float>>& eval,
                                         const std::vector<bool>& failed, const BandFitter& fit,
                                         const std::vector<double>& alphas,
                                         const std::vector<int>& onsets) {
  std::vector<TradeoffPoint> out;
  for (double a : alphas) out.push_back({a, Evaluate(eval, failed, fit(calib, a), onsets)});
  return out;
}

Metrics AverageOverAlphas(const std::vector<std::vector<float>>& calib,
                          const std::vector<std::vector<float>>& eval,
                          const std::vector<bool>& failed, const BandFitter& fit,
                          const std::vector<double>& alphas, const std::vector<int>& onsets) {
  std::vector<Metrics> ms;
  for (const auto& p : TradeoffCurve(calib, eval, failed, fit, alphas, onsets)) ms.push_back(p.metrics);
  return Average(ms);
}

}  // namespace fdb::detector
