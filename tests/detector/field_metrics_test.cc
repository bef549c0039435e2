#include "detector/field_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "detector/metrics.h"

namespace fdb::detector {
namespace {

TEST(FieldMetrics, AurocOfHandCountedPairs) {
  // pairs (pos > neg): 0.9 beats both, 0.8 both, 0.4 only 0.3: 5 of 6
  EXPECT_DOUBLE_EQ(Auroc({0.9, 0.8, 0.4}, {0.5, 0.3}), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(Auroc({0.5}, {0.5}), 0.5);  // a tie counts one half
  EXPECT_DOUBLE_EQ(Auroc({1, 2}, {3, 4}), 0.0);
  EXPECT_TRUE(std::isnan(Auroc({}, {1.0})));
  EXPECT_TRUE(std::isnan(Auroc({1.0}, {})));
}

// the rank formula against the Mann-Whitney U statistic counted pair by pair, with many ties
TEST(FieldMetrics, AurocEqualsMannWhitneyUOverPairs) {
  core::Rng rng(3, "auroc-test");
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> pos, neg;
    const int np = rng.UniformInt(1, 40), nn = rng.UniformInt(1, 40);
    for (int i = 0; i < np; ++i) pos.push_back(rng.UniformInt(0, 6) + 1.0);  // shifted up
    for (int i = 0; i < nn; ++i) neg.push_back(rng.UniformInt(0, 5));
    double u = 0;
    for (double p : pos)
      for (double n : neg) u += p > n ? 1.0 : p == n ? 0.5 : 0.0;
    EXPECT_NEAR(Auroc(pos, neg), u / (np * nn), 1e-12) << trial;
  }
}

TEST(FieldMetrics, AveragePrecisionOfHandComputedRankings) {
  // ranking P N P N: precision 1 at recall 0.5, 2/3 at recall 1 -> (1 + 2/3) / 2
  EXPECT_NEAR(AveragePrecision({0.9, 0.4}, {0.8, 0.3}), 5.0 / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(AveragePrecision({0.9, 0.8}, {0.1}), 1.0);
  // a tie between a positive and a negative is one threshold: precision 1/2
  EXPECT_DOUBLE_EQ(AveragePrecision({0.5}, {0.5}), 0.5);
  EXPECT_TRUE(std::isnan(AveragePrecision({}, {0.5})));
  EXPECT_DOUBLE_EQ(AveragePrecision({0.5}, {}), 1.0);
}

TEST(FieldMetrics, PrefixMaxTakesTheFirstCeilFractionOfWindows) {
  const std::vector<float> c = {1, 5, 2, 7};
  EXPECT_EQ(PrefixMax(c, 0.25), 1);
  EXPECT_EQ(PrefixMax(c, 0.5), 5);
  EXPECT_EQ(PrefixMax(c, 0.75), 5);
  EXPECT_EQ(PrefixMax(c, 1.0), 7);
  EXPECT_EQ(PrefixMax({3, 9, 1}, 0.5), 9);  // ceil(1.5) = 2 windows
  EXPECT_EQ(PrefixMax({3, 9, 1}, 0.0), 3);  // at least one window
  EXPECT_THROW(PrefixMax({}, 1.0), Error);
}

TEST(FieldMetrics, WilsonIntervalsOfKnownCases) {
  // 5 of 10: the textbook 95 % interval [0.2366, 0.7634]; 0 and 10 of 10 reach the bounds
  const Interval half = Wilson(0.5, 10);
  EXPECT_NEAR(half.low, 0.23659, 1e-4);
  EXPECT_NEAR(half.high, 0.76341, 1e-4);
  const Interval none = Wilson(0.0, 10), all = Wilson(1.0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.27753, 1e-4);
  EXPECT_NEAR(all.low, 0.72247, 1e-4);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  EXPECT_TRUE(std::isnan(Wilson(0.5, 0).low));
}

TEST(FieldMetrics, PatienceNeedsConsecutiveExceedances) {
  const Band b = FixedBand(0.5f);
  const std::vector<float> s = {0.6f, 0.1f, 0.7f, 0.8f, 0.2f};
  EXPECT_EQ(FirstAlarm(s, b), 0);
  EXPECT_EQ(FirstAlarm(s, b, 2), 3);  // the second of two in a row
  EXPECT_EQ(FirstAlarm(s, b, 3), -1);
  // with patience 2 the first curve's failure goes undetected
  const Metrics m1 = Evaluate({{0.6f, 0.1f}, {0.1f, 0.1f}}, {true, false}, b);
  const Metrics m2 = Evaluate({{0.6f, 0.1f}, {0.1f, 0.1f}}, {true, false}, b, {}, 2);
  EXPECT_DOUBLE_EQ(m1.tpr, 1.0);
  EXPECT_DOUBLE_EQ(m2.tpr, 0.0);
  EXPECT_THROW(Evaluate({{0.6f}}, {true}, b, {}, 0), Error);
}

TEST(FieldMetrics, FalseAlarmTimingOverAlarmingSuccesses) {
  const Band b = FixedBand(0.5f);
  const AlarmTiming t = FalseAlarmTiming(
      {{0.1f, 0.6f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f, 0.9f}, {0.1f, 0.1f}, {0.9f, 0.9f}},
      {false, false, false, true}, b);
  EXPECT_EQ(t.n, 2);  // the failure is not a false alarm; the quiet success none
  EXPECT_DOUBLE_EQ(t.mean, 0.5);
  EXPECT_NEAR(t.sd, std::sqrt(0.125), 1e-12);
  EXPECT_TRUE(std::isnan(FalseAlarmTiming({{0.1f}}, {false}, b).mean));
}

TEST(FieldMetrics, HorizonAurocSeesALateSpikeOnlyAtTheEnd) {
  const std::vector<std::vector<float>> curves = {{0, 0, 0, 1}, {0, 0, 0, 1}, {0.5f, 0.5f, 0.5f, 0.5f}};
  const ThresholdFree m = ThresholdFreeMetrics(curves, {true, true, false});
  EXPECT_DOUBLE_EQ(m.horizon_auroc[0], 0.0);
  EXPECT_DOUBLE_EQ(m.horizon_auroc[2], 0.0);
  EXPECT_DOUBLE_EQ(m.horizon_auroc[3], 1.0);
  EXPECT_DOUBLE_EQ(m.auroc, 1.0);
  EXPECT_DOUBLE_EQ(m.pr_auc, 1.0);
  EXPECT_THROW(ThresholdFreeMetrics(curves, {true}), Error);
  EXPECT_THROW(ThresholdFreeMetrics({{}}, {true}), Error);
}

// 100 failures of which 70 alarm, 100 successes of which 80 stay quiet: bACC 0.75 with the
// binomial standard error 0.5 sqrt(0.21 / 100 + 0.16 / 100) = 0.0304; the bootstrap's 95 %
// interval must be about +-1.96 of it around 0.75
TEST(FieldMetrics, BootstrapBaccMatchesTheBinomialStandardError) {
  std::vector<std::vector<float>> curves;
  std::vector<bool> failed;
  for (int i = 0; i < 100; ++i) {
    curves.push_back({i < 70 ? 0.9f : 0.1f});
    failed.push_back(true);
  }
  for (int i = 0; i < 100; ++i) {
    curves.push_back({i < 80 ? 0.1f : 0.9f});
    failed.push_back(false);
  }
  const std::vector<Band> bands = {FixedBand(0.5f)};
  const Interval ci = BootstrapBacc(curves, failed, bands, 4000, 1);
  const double se = 0.5 * std::sqrt(0.21 / 100 + 0.16 / 100);
  EXPECT_NEAR(ci.high - ci.low, 2 * 1.96 * se, 0.15 * 2 * 1.96 * se);
  EXPECT_NEAR(0.5 * (ci.low + ci.high), 0.75, 0.01);
  // deterministic for a seed, another seed draws other resamples
  const Interval again = BootstrapBacc(curves, failed, bands, 4000, 1);
  EXPECT_EQ(ci.low, again.low);
  EXPECT_EQ(ci.high, again.high);
  const Interval other = BootstrapBacc(curves, failed, bands, 500, 2);
  EXPECT_TRUE(other.low != ci.low || other.high != ci.high);
  // a perfect detector is perfect in every resample; an empty class gives no interval
  std::vector<std::vector<float>> perfect = {{0.9f}, {0.9f}, {0.1f}};
  const Interval p = BootstrapBacc(perfect, {true, true, false}, bands, 100);
  EXPECT_EQ(p.low, 1.0);
  EXPECT_EQ(p.high, 1.0);
  EXPECT_TRUE(std::isnan(BootstrapBacc({{0.9f}}, {true}, bands).low));
  EXPECT_THROW(BootstrapBacc(perfect, {true, true, false}, bands, 0), Error);
  EXPECT_THROW(BootstrapBacc(perfect, {true, true, false}, {}, 10), Error);
  EXPECT_THROW(BootstrapBacc(perfect, {true, true, false}, bands, 10, 0, 1.5), Error);
}

}  // namespace
}  // namespace fdb::detector
