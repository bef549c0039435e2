// Hand-computed metrics on a small case.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "detector/metrics.h"

namespace fdb::detector {
namespace {

// F1 alarms at window 1 of 4 (time 0.25), F2 never; S1 clean, S2 false alarm, S3 clean.
const std::vector<std::vector<float>> kCurves{
    {0.1f, 0.6f, 0.7f, 0.2f}, {0.1f, 0.2f}, {0.1f, 0.2f}, {0.9f}, {0.4f, 0.4f, 0.4f}};
const std::vector<bool> kFailed{true, true, false, false, false};

TEST(Metrics, HandComputedSmallCase) {
  const Metrics m = Evaluate(kCurves, kFailed, FixedBand(0.5f), {2, -1, -1, -1, -1});
  EXPECT_EQ(m.positives, 2);
  EXPECT_EQ(m.negatives, 3);
  EXPECT_DOUBLE_EQ(m.tpr, 0.5);
  EXPECT_DOUBLE_EQ(m.tnr, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.bacc, 7.0 / 12);
  EXPECT_NEAR(m.wacc, 0.6 * 2.0 / 3 + 0.4 * 0.5, 1e-12);        // beta = 3/5
  EXPECT_NEAR(m.twa, 0.5 * ((1 - 0.25) / 2 + 2.0 / 3), 1e-12);  // only the TP counts
  EXPECT_DOUBLE_EQ(m.detection_time, 0.25);
  EXPECT_DOUBLE_EQ(m.detection_time_all, (0.25 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(m.lag, -1.0);  // alarm at window 1, onset window 2
  EXPECT_EQ(m.lag_count, 1);
  EXPECT_EQ(FirstAlarm(kCurves[0], FixedBand(0.5f)), 1);
  EXPECT_EQ(FirstAlarm(kCurves[1], FixedBand(0.5f)), -1);
}

TEST(Metrics, TimeVaryingBandUsesPerWindowThreshold) {
  Band b;
  b.method = "functional";
  b.mu = {0.5f, 0.1f};
  b.sigma = {1.f, 1.f};
  b.h = 0.1;  // u = [0.6, 0.2, 0.2, ...]
  EXPECT_EQ(FirstAlarm({0.55f, 0.15f, 0.25f}, b), 2);
  EXPECT_EQ(FirstAlarm({0.6f}, b), 0);  // s >= u alarms
}

TEST(Metrics, UndefinedRatesAreNaNAndBadInputThrows) {
  const Metrics m = Evaluate({{0.1f}}, {false}, FixedBand(0.5f));
  EXPECT_TRUE(std::isnan(m.tpr));
  EXPECT_DOUBLE_EQ(m.tnr, 1.0);
  EXPECT_THROW(Evaluate({{0.1f}}, {false, true}, FixedBand(0.5f)), Error);
  EXPECT_THROW(Evaluate({{}}, {false}, FixedBand(0.5f)), Error);
  EXPECT_THROW(Evaluate({{0.1f}}, {false}, FixedBand(0.5f), {1, 2}), Error);
}

TEST(Metrics, AlphaGridAndAveraging) {
  const auto g = AlphaGrid();
  ASSERT_EQ(g.size(), 100u);
  EXPECT_DOUBLE_EQ(g.front(), 0.01);
  EXPECT_DOUBLE_EQ(g.back(), 1.0);
  EXPECT_EQ(ReportAlphas(), (std::vector<double>{0.15, 0.20, 0.25}));
  // a fitter whose threshold is 1 - alpha: three known operating points
  BandFitter fit = [](const std::vector<std::vector<float>>&, double a) { return FixedBand(float(1 - a)); };
  const std::vector<std::vector<float>> eval{{0.8f}, {0.77f}, {0.1f}};
  const std::vector<bool> failed{true, true, false};
  const auto curve = TradeoffCurve({{0.f}}, eval, failed, fit, ReportAlphas());
  ASSERT_EQ(curve.size(), 3u);
  EXPECT_DOUBLE_EQ(curve[0].metrics.tpr, 0.0);  // u = 0.85
  EXPECT_DOUBLE_EQ(curve[1].metrics.tpr, 0.5);  // u = 0.80
  EXPECT_DOUBLE_EQ(curve[2].metrics.tpr, 1.0);  // u = 0.75
  const Metrics avg = AverageOverAlphas({{0.f}}, eval, failed, fit);
  EXPECT_DOUBLE_EQ(avg.tpr, 0.5);
  EXPECT_DOUBLE_EQ(avg.bacc, (0.5 + 0.75 + 1.0) / 3);
  EXPECT_EQ(avg.positives, 2);  // the eval set's counts; the detected share is avg.tpr
  EXPECT_EQ(avg.negatives, 1);
  // the sweep's functional fitter never throws for tiny alpha
  const auto sweep = TradeoffCurve({{0.1f}, {0.2f}, {0.3f}}, eval, failed, FunctionalBandFitter(1));
  EXPECT_EQ(sweep.size(), 100u);
  EXPECT_DOUBLE_EQ(sweep.front().metrics.tpr, 0.0);  // never alarms
}

}  // namespace
}  // namespace fdb::detector
