#include "baselines/sampling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "baselines/registry.h"
#include "tests/baselines/test_data.h"

namespace fdb::baselines {
namespace {

MatrixD Gaussian(int n, int d, double shift, uint64_t seed) {
  core::Rng rng(seed, "test-gauss");
  MatrixD x(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) x(i, j) = rng.Normal() + (j == 0 ? shift : 0.0);
  return x;
}

TEST(ClusterEntropy, HandMadeClusters) {
  // 5 points near (0, 0), 3 near (1, 0), 2 near (0, 1)
  MatrixD x(10, 2);
  x << 0, 0, 0.01, 0, 0, 0.01, -0.01, 0, 0, -0.01,  //
      1, 0, 1.01, 0, 0.99, 0.01,                      //
      0, 1, 0.01, 1.01;
  const double want = -(0.5 * std::log(0.5) + 0.3 * std::log(0.3) + 0.2 * std::log(0.2));
  for (const char* l : {"single", "complete", "average", "ward"}) {
    const Linkage link = ParseLinkage(l);
    auto sizes = AgglomerativeClusterSizes(x, 0.2, link);
    std::sort(sizes.begin(), sizes.end());
    EXPECT_EQ(sizes, (std::vector<int>{2, 3, 5})) << l;
    EXPECT_NEAR(ClusterEntropy(x, 0.2, link), want, 1e-12) << l;
    EXPECT_NEAR(ClusterEntropy(x, 1e-4, link), std::log(10.0), 1e-12) << l;  // all singletons
    EXPECT_NEAR(ClusterEntropy(x, 100.0, link), 0.0, 1e-12) << l;            // one cluster
  }
  EXPECT_THROW(ParseLinkage("median"), Error);
}

TEST(ClusterEntropy, SingleLinkageChainsWhereCompleteDoesNot) {
  MatrixD x(3, 1);
  x << 0, 0.15, 0.3;  // neighbours 0.15 apart, ends 0.3 apart
  EXPECT_EQ(AgglomerativeClusterSizes(x, 0.2, Linkage::kSingle).size(), 1u);
  EXPECT_EQ(AgglomerativeClusterSizes(x, 0.2, Linkage::kComplete).size(), 2u);
}

TEST(Mmd, ZeroForIdenticalSets) {
  const MatrixD x = Gaussian(20, 3, 0, 1);
  EXPECT_NEAR(MmdRbf(x, x, 0.7), 0.0, 1e-12);
  EXPECT_GT(MmdRbf(x, Gaussian(20, 3, 2.0, 2), 0.7), 0.1);
}

TEST(Mmd, ShiftedGaussiansMatchTheClosedForm) {
  // X ~ N(0, I), Y ~ N(delta e1, I) in D = 2, k = exp(-gamma ||a - b||^2):
  // E k(X, X') = (1 + 4 gamma)^(-D/2) = c, E k(X, Y) = c exp(-gamma delta^2 / (1 + 4 gamma)),
  // MMD^2 = 2 c (1 - exp(...)); the biased estimator adds (2 / N)(1 - c) in expectation.
  const int N = 1500, D = 2;
  const double gamma = 0.25, delta = 1.0;
  const double c = std::pow(1 + 4 * gamma, -D / 2.0);
  const double e = std::exp(-gamma * delta * delta / (1 + 4 * gamma));
  const double want = 2 * c * (1 - e) + 2.0 / N * (1 - c);
  const double got = MmdRbf(Gaussian(N, D, 0, 3), Gaussian(N, D, delta, 4), gamma);
  EXPECT_NEAR(got, want, 0.01) << "closed form " << want;
}

TEST(Mmd, MedianHeuristic) {
  MatrixD x(2, 1), y(1, 1);
  x << 0, 1;
  y << 3;
  // squared distances 1, 9, 4 -> median 4 -> gamma = 1 / 8
  EXPECT_DOUBLE_EQ(MedianHeuristicGamma(x, y), 1.0 / 8.0);
  EXPECT_DOUBLE_EQ(MedianHeuristicGamma(MatrixD::Zero(2, 2), MatrixD::Zero(2, 2)), 1.0);
}

TEST(EigenScore, IsotropicSample) {
  // (+-a, 0), (0, +-a): unbiased covariance (2 a^2 / 3) I
  const double a = 1.5, eps = 1e-3;
  MatrixD x(4, 2);
  x << a, 0, -a, 0, 0, a, 0, -a;
  EXPECT_NEAR(EigenScore(x, eps), 2 * std::log(2 * a * a / 3 + eps), 1e-10);
  // the same points in D = 6 > N = 4 (Gram path): four more zero eigenvalues
  MatrixD y = MatrixD::Zero(4, 6);
  y.leftCols(2) = x;
  EXPECT_NEAR(EigenScore(y, eps), 2 * std::log(2 * a * a / 3 + eps) + 4 * std::log(eps), 1e-9);
  // a large isotropic sample: log det ~ D log(sigma^2 + eps)
  const MatrixD z = Gaussian(20000, 3, 0, 5) * 0.5;
  EXPECT_NEAR(EigenScore(z, eps), 3 * std::log(0.25 + eps), 0.05);
}

TEST(Ace, UniformHistogramHasLogNEntropyPerChunkStep) {
  // 8 samples spread over 8 distinct cells in every chunk step: entropy log 8 each, H = 3
  const int N = 8, H = 3, A = 2;
  core::Episode e;
  e.id = 1;
  e.length = 4;
  e.embeddings = core::MatrixF::Zero(4, 2);
  core::TensorF s;
  s.shape = {1, N, H, A};
  s.data.resize(size_t(s.size()));
  for (int n = 0; n < N; ++n)
    for (int h = 0; h < H; ++h) {
      s.data[size_t((n * H + h) * A + 0)] = float(n);  // dim 0: 0..7, range 7, cells 0.21
      s.data[size_t((n * H + h) * A + 1)] = 0.f;        // dim 1: zero range -> one cell
    }
  e.samples = s;
  e.inference_steps = {0};
  AceScorer ace;
  detector::FitOptions o;
  o.window = 4;
  ace.Fit({&e}, o);
  EXPECT_NEAR(ace.cell()[0], 0.03 * 7, 1e-12);
  const std::vector<float> out = ace.Score(e);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0], H * std::log(double(N)), 1e-5);
  // all samples in one cell: zero
  MatrixD same = MatrixD::Zero(5, 2);
  EXPECT_NEAR(HistogramEntropy(same, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)), 0.0, 1e-12);
}

TEST(Stac, ComparesTheOverlapOfConsecutiveChunks) {
  // chunks of H = 4, one inference every 2 steps; inference 1 repeats the overlap of inference
  // 0 exactly, so its MMD is 0; inference 2 is shifted, so its MMD is positive
  const int N = 6, H = 4, A = 2;
  core::Episode e;
  e.id = 2;
  e.length = 6;
  e.embeddings = core::MatrixF::Zero(6, 2);
  core::TensorF s;
  s.shape = {3, N, H, A};
  s.data.resize(size_t(s.size()));
  core::Rng rng(1, "test-stac");
  // a trajectory per sample: value at absolute step t for sample n
  auto traj = [&](int n, int t, int a) { return float(0.1 * n + 0.05 * t + a); };
  for (int m = 0; m < 3; ++m)
    for (int n = 0; n < N; ++n)
      for (int h = 0; h < H; ++h)
        for (int a = 0; a < A; ++a)
          s.data[size_t(((m * N + n) * H + h) * A + a)] = traj(n, 2 * m + h, a) + (m == 2 ? 1.f : 0.f);
  e.samples = s;
  e.inference_steps = {0, 2, 4};
  StacScorer stac;
  const SampleView v = CheckSamples(e, "stac");
  const std::vector<double> u = stac.PerInference(v);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_NEAR(u[1], 0.0, 1e-12);
  EXPECT_GT(u[2], 0.1);
  // the overlap of m = 1 vs m = 2 by hand
  const MatrixD prev = InferenceSamples(v, 1, 2, 4), cur = InferenceSamples(v, 2, 0, 2);
  EXPECT_NEAR(u[2], MmdRbf(prev, cur, MedianHeuristicGamma(prev, cur)), 1e-12);
}

TEST(Stac, SingleStepPoliciesCompareAdjacentSamples) {
  auto eps = testing::TinyData(2, 3, 4, false);
  core::Episode& e = eps[0];
  testing::AddSamplesAndTokens(e, 5, 1, 3, 1, 7, 4);  // H = 1, every step
  const SampleView v = CheckSamples(e, "stac");
  const std::vector<double> u = StacScorer().PerInference(v);
  for (int m = 1; m < 4; ++m) {
    const MatrixD a = InferenceSamples(v, m - 1), b = InferenceSamples(v, m);
    EXPECT_NEAR(u[size_t(m)], MmdRbf(a, b, MedianHeuristicGamma(a, b)), 1e-12);
  }
}

TEST(Sampling, HoldAndPoolAreCausal) {
  const std::vector<double> h = HoldInferences({1, 2, 3}, {1, 3, 4}, 6, -1);
  EXPECT_EQ(h, (std::vector<double>{-1, 1, 1, 2, 3, 3}));
  const std::vector<float> p = PoolSteps(h, 4);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_FLOAT_EQ(p[0], 3.0f / 4);
  EXPECT_FLOAT_EQ(p[1], 3.0f);
}

TEST(Sampling, BadSamplesNameTheProblem) {
  auto eps = testing::TinyData(4, 3, 6);
  EigenScoreScorer es;
  detector::FitOptions o;
  es.Fit(testing::Ptrs(eps), o);
  core::Episode bad = eps[0];
  bad.samples->data[3] = std::nanf("");
  try {
    es.Score(bad);
    FAIL();
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("non-finite action sample"), std::string::npos) << err.what();
  }
  core::Episode steps = eps[0];
  steps.inference_steps.pop_back();
  EXPECT_THROW(es.Score(steps), Error);
  core::Episode none = eps[0];
  none.samples.reset();
  EXPECT_THROW(es.Score(none), Error);
  EXPECT_THROW(es.Fit({&none}, o), Error);
}

TEST(ClusterEntropy, RecordedColumnsStandInForMissingSamples) {
  // real OpenVLA rollouts keep per-step statistics of their 10 samples, not the samples
  EXPECT_EQ(RecordedClusterEntropyColumn(0.05), "action/entropy_linkage.05");
  EXPECT_EQ(RecordedClusterEntropyColumn(0.01), "action/entropy_linkage.01");
  auto eps = testing::TinyData(4, 3, 6);
  const std::vector<std::string> names = {"action/total_var", "action/entropy_linkage.05"};
  for (auto& e : eps) {
    e.samples.reset();
    e.inference_steps.clear();
    core::MatrixF v(e.length, 2);
    for (int t = 0; t < e.length; ++t) v(t, 0) = 9.f, v(t, 1) = float(t % 3) + 0.5f * float(e.id);
    e.sample_stats = core::Episode::SampleStats{names, v};
  }
  EXPECT_EQ(NotApplicableReason("cluster-entropy", eps[0]), "");
  EXPECT_NE(NotApplicableReason("eigenscore", eps[0]), "");
  ClusterEntropyScorer ce;  // eps 0.05
  detector::FitOptions o;
  o.window = 4;
  ce.Fit(testing::Ptrs(eps), o);
  for (const auto& e : eps) {
    std::vector<double> per_step(size_t(e.length));
    for (int t = 0; t < e.length; ++t) per_step[size_t(t)] = e.sample_stats->values(t, 1);
    EXPECT_EQ(ce.Score(e), PoolSteps(per_step, 4)) << e.id;  // window means of the column
  }
  // another eps has no recorded column: a clear error naming it and what was recorded
  ClusterEntropyScorer other(ClusterEntropyConfig{0.1, "ward"});
  try {
    other.Fit(testing::Ptrs(eps), o);
    FAIL();
  } catch (const Error& err) {
    const std::string w = err.what();
    EXPECT_NE(w.find("action/entropy_linkage.1"), std::string::npos) << w;
    EXPECT_NE(w.find("recorded: action/total_var, action/entropy_linkage.05"), std::string::npos) << w;
  }
  core::Episode bare = eps[1];
  bare.sample_stats.reset();
  EXPECT_THROW(ce.Score(bare), Error);
  EXPECT_NE(NotApplicableReason("cluster-entropy", bare), "");
}

}  // namespace
}  // namespace fdb::baselines
