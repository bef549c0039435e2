// Known answers for the bands, computed by hand, and the empirical coverage guarantee.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "detector/conformal.h"

namespace fdb::detector {
namespace {

TEST(Conformal, PadRepeatsLastValueAndRankIsRobust) {
  const auto p = PadCurves({{1, 2}, {3}});
  EXPECT_EQ(p[1], (std::vector<float>{3, 3}));
  EXPECT_EQ(ConformalRank(24, 0.2), 20);  // 25 * 0.8 = 20 exactly, not 21
  EXPECT_EQ(ConformalRank(3, 0.5), 2);
  EXPECT_EQ(ConformalRank(3, 0.2), 4);    // > n: too small
  EXPECT_EQ(ConformalRank(5, 1.0), 1);
}

// split = 0.5 of 6 curves; seed chosen freely since the test checks order-free cases below
TEST(Conformal, FunctionalBandHandComputed) {
  // A = {[0,0], [2,2], [1,4]}: mu = [1,2]; residual sups 2, 1, 2; alpha 0.5 -> k = 2, gamma = 2,
  // all kept: sigma = [1, 2]. B = {[1.5,2], [1,3], [3,2]}: R = 0.5, 0.5, 2 -> k = 2: h = 0.5.
  const std::vector<std::vector<float>> a{{0, 0}, {2, 2}, {1, 4}}, b{{1.5f, 2}, {1, 3}, {3, 2}};
  const Band band = FitFunctionalBandOnSplit(a, b, 0.5);
  EXPECT_NEAR(band.mu[0], 1, 1e-6);
  EXPECT_NEAR(band.mu[1], 2, 1e-6);
  EXPECT_NEAR(band.sigma[0], 1, 1e-6);
  EXPECT_NEAR(band.sigma[1], 2, 1e-6);
  EXPECT_NEAR(band.h, 0.5, 1e-6);
  EXPECT_NEAR(band.upper(0), 1.5, 1e-6);
  EXPECT_NEAR(band.upper(1), 3.0, 1e-6);
  EXPECT_NEAR(band.upper(7), 3.0, 1e-6);  // past the end: the last value
  EXPECT_TRUE(band.Alarm(1, 3.0f));
  EXPECT_FALSE(band.Alarm(1, 2.9f));
}

TEST(Conformal, AdaptiveSigmaExcludesOutliers) {
  // A = {[0,0],[0,0],[0,9]}: mu = [0,3]; sups 3, 3, 6; alpha 0.5: k = 2, gamma = 3 -> the
  // outlier is left out and sigma = [0, 3] (+1e-8)
  const Band band = FitFunctionalBandOnSplit({{0, 0}, {0, 0}, {0, 9}}, {{0, 0}, {0, 0}, {0, 0}}, 0.5);
  EXPECT_NEAR(band.sigma[0], 0, 1e-6);
  EXPECT_NEAR(band.sigma[1], 3, 1e-6);
}

TEST(Conformal, TooSmallCalibrationThrowsOrNeverAlarms) {
  const std::vector<std::vector<float>> a{{0, 0}, {2, 2}, {1, 4}}, b{{1.5f, 2}, {1, 3}, {3, 2}};
  EXPECT_THROW(FitFunctionalBandOnSplit(a, b, 0.2), Error);
  const Band inf = FitFunctionalBandOnSplit(a, b, 0.2, SmallCalibration::kNeverAlarm);
  EXPECT_TRUE(std::isinf(inf.h));
  EXPECT_FALSE(inf.warning.empty());
  EXPECT_FALSE(inf.Alarm(0, 1e30f));
  EXPECT_THROW(FitFunctionalBand({}, 0.1), Error);
  EXPECT_THROW(FitFunctionalBand({{0.1f, NAN}}, 0.5), Error);
  EXPECT_THROW(FitFunctionalBand({{0.1f}}, 0.0), Error);
}

TEST(Conformal, TooSmallCalibrationCanFallBackToTheLargestValue) {
  // split conformal on maxima {0.2, 0.5, 0.4}: alpha 0.1 needs rank ceil(4 * 0.9) = 4 > 3
  const std::vector<std::vector<float>> c{{0.1f, 0.2f}, {0.5f, 0.3f}, {0.4f, 0.0f}};
  EXPECT_THROW(FitSplitConformal(c, 0.1), Error);
  const Band big = FitSplitConformal(c, 0.1, SmallCalibration::kLargest);
  EXPECT_FLOAT_EQ(float(big.upper(0)), 0.5f);
  EXPECT_NE(big.warning.find("largest"), std::string::npos);
  // with enough curves for the rank nothing changes and no warning is set
  const Band ok = FitSplitConformal(c, 0.5, SmallCalibration::kLargest);
  EXPECT_FLOAT_EQ(float(ok.upper(0)), 0.4f);  // rank ceil(4 * 0.5) = 2: second smallest
  EXPECT_TRUE(ok.warning.empty());
  // functional: h is the largest one-sided score of the h-part
  const std::vector<std::vector<float>> a{{0, 0}, {2, 2}, {1, 4}}, b{{1.5f, 2}, {1, 3}, {3, 2}};
  const Band f = FitFunctionalBandOnSplit(a, b, 0.2, SmallCalibration::kLargest);
  EXPECT_TRUE(std::isfinite(f.h));
  for (const auto& curve : b)
    for (size_t t = 0; t < curve.size(); ++t) EXPECT_LE(curve[t], f.upper(t) + 1e-5);
  EXPECT_FALSE(f.warning.empty());
}

TEST(Conformal, SplitAndFixedHandComputed) {
  // maxima 0.1, 0.5, 0.3, 0.9; alpha 0.4: k = ceil(5 * 0.6) = 3 -> 0.5
  const Band s = FitSplitConformal({{0.1f}, {0.2f, 0.5f}, {0.3f}, {0.9f, 0.1f}}, 0.4);
  EXPECT_NEAR(s.upper(0), 0.5, 1e-7);
  EXPECT_NEAR(s.upper(100), 0.5, 1e-7);
  EXPECT_THROW(FitSplitConformal({{0.1f}}, 0.1), Error);
  EXPECT_NEAR(FixedBand(0.7f).upper(3), 0.7, 1e-7);
  EXPECT_THROW(FixedBand(NAN), Error);
}

// success curves from one distribution: a random level, a drift and noise, random lengths
std::vector<std::vector<float>> SuccessCurves(int n, uint64_t seed) {
  std::vector<std::vector<float>> out;
  for (int i = 0; i < n; ++i) {
    core::Rng rng(seed, "coverage", uint64_t(i));
    const int len = rng.UniformInt(20, 40);
    const double level = 0.2 + 0.05 * rng.Normal();
    std::vector<float> c;
    double x = level;
    for (int t = 0; t < len; ++t) {
      x = 0.8 * x + 0.2 * level + 0.03 * rng.Normal() + 0.002 * t;
      c.push_back(float(x));
    }
    out.push_back(c);
  }
  return out;
}

TEST(Conformal, EmpiricalFalseAlarmRateWithinAlphaPlusFivePoints) {
  const auto calib = SuccessCurves(400, 1);
  const auto fresh = SuccessCurves(3000, 2);
  for (double alpha : {0.1, 0.2}) {
    BandOptions o;
    o.seed = 3;
    const Band band = FitFunctionalBand(calib, alpha, o);
    int alarms = 0;
    for (const auto& c : fresh) {
      // test curves are padded like calibration curves (the band repeats its last value)
      for (size_t t = 0; t < c.size(); ++t)
        if (band.Alarm(t, c[t])) {
          ++alarms;
          break;
        }
    }
    const double far = double(alarms) / double(fresh.size());
    EXPECT_LE(far, alpha + 0.05) << "alpha " << alpha;
    EXPECT_GE(far, alpha - 0.1) << "alpha " << alpha << " (band far too wide)";
    const Band split = FitSplitConformal(calib, alpha);
    alarms = 0;
    for (const auto& c : fresh)
      for (size_t t = 0; t < c.size(); ++t)
        if (split.Alarm(t, c[t])) {
          ++alarms;
          break;
        }
    EXPECT_LE(double(alarms) / double(fresh.size()), alpha + 0.05);
  }
}

}  // namespace
}  // namespace fdb::detector
