#include "core/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

namespace fdb::core {
namespace {

std::vector<uint64_t> Draw(Rng rng, int n) {
  std::vector<uint64_t> v;
  for (int i = 0; i < n; ++i) v.push_back(rng.NextU64());
  return v;
}

TEST(StreamKey, DeterministicAndSensitiveToEveryInput) {
  EXPECT_EQ(StreamKey(7, "collect", 3), StreamKey(7, "collect", 3));
  std::set<uint64_t> keys;
  for (uint64_t seed : {0ULL, 1ULL, 2ULL}) {
    for (const char* purpose : {"", "collect", "split", "collecT"}) {
      for (uint64_t index : {0ULL, 1ULL, 1000ULL}) keys.insert(StreamKey(seed, purpose, index));
    }
  }
  EXPECT_EQ(keys.size(), 3u * 4u * 3u);
  EXPECT_EQ(StreamKey(5, "x"), StreamKey(5, "x", 0));
}

TEST(StreamKey, KnownAnswer) {
  // pins the derivation (checked against a python transcription of SplitMix64 + FNV-1a):
  // changing it would silently change every collected dataset
  EXPECT_EQ(StreamKey(42, "collect", 7), 17568007206772359029ULL);
  Rng a(42, "collect", 7);
  EXPECT_EQ(a.NextU64(), 4594797027935742765ULL);  // std::mt19937_64 is fully specified
  EXPECT_NEAR(a.Uniform(), 0.4156248365964641, 1e-16);
  EXPECT_NEAR(a.Normal(), -0.58384908532616264, 1e-12);  // libm may differ in the last bits
  Rng b(StreamKey(42, "collect", 7));
  EXPECT_EQ(b.NextU64(), 4594797027935742765ULL);
}

TEST(Rng, SameStreamSameSequenceOtherStreamsDiffer) {
  EXPECT_EQ(Draw(Rng(1, "policy", 4), 100), Draw(Rng(1, "policy", 4), 100));
  EXPECT_NE(Draw(Rng(1, "policy", 4), 100), Draw(Rng(1, "policy", 5), 100));
  EXPECT_NE(Draw(Rng(1, "policy", 4), 100), Draw(Rng(1, "init", 4), 100));
  EXPECT_NE(Draw(Rng(1, "policy", 4), 100), Draw(Rng(2, "policy", 4), 100));

  Rng x(9, "dists"), y(9, "dists");
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(x.Normal(), y.Normal());
    ASSERT_EQ(x.Uniform(), y.Uniform());
    ASSERT_EQ(x.UniformInt(-3, 8), y.UniformInt(-3, 8));
  }
}

TEST(Rng, UniformRangeAndMoments) {
  Rng rng(3, "uniform");
  double sum = 0, sq = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sq += u * u;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
  for (int i = 0; i < 1000; ++i) {
    const double u = rng.Uniform(-2.0, 5.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 5.0);
  }
}

TEST(Rng, NormalMeanAndVariance) {
  Rng rng(11, "normal");
  const int n = 100000;
  double sum = 0, sq = 0, cube = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sq += z * z;
    cube += z * z * z;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  // 5 standard errors: sd(mean) = 1/sqrt(n) ~ 0.0032, sd(var) ~ sqrt(2/n) ~ 0.0045
  EXPECT_NEAR(mean, 0.0, 0.016);
  EXPECT_NEAR(var, 1.0, 0.023);
  EXPECT_NEAR(cube / n, 0.0, 0.04);

  Rng shifted(11, "normal2");
  double s2 = 0, q2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = shifted.Normal(3.0, 0.5);
    s2 += z;
    q2 += z * z;
  }
  const double m2 = s2 / n;
  EXPECT_NEAR(m2, 3.0, 0.01);
  EXPECT_NEAR(q2 / n - m2 * m2, 0.25, 0.01);
}

TEST(Rng, UniformIntCoversRangeEvenly) {
  Rng rng(5, "int");
  std::vector<int> counts(11, 0);
  const int n = 110000;
  for (int i = 0; i < n; ++i) {
    const int k = rng.UniformInt(-5, 5);
    ASSERT_GE(k, -5);
    ASSERT_LE(k, 5);
    ++counts[static_cast<size_t>(k + 5)];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);  // ~5 sd
  EXPECT_EQ(rng.UniformInt(4, 4), 4);
  // the full int range must not overflow
  bool neg = false, pos = false;
  for (int i = 0; i < 100; ++i) {
    const int k = rng.UniformInt(INT32_MIN, INT32_MAX);
    neg |= k < 0;
    pos |= k > 0;
  }
  EXPECT_TRUE(neg && pos);
}

TEST(Rng, Bernoulli) {
  Rng rng(8, "coin");
  int heads = 0;
  for (int i = 0; i < 100000; ++i) heads += rng.Bernoulli(0.3);
  EXPECT_NEAR(heads, 30000, 800);
  EXPECT_FALSE(rng.Bernoulli(0.0));
  EXPECT_TRUE(rng.Bernoulli(1.0));
}

}  // namespace
}  // namespace fdb::core
