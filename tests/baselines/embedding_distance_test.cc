#include "baselines/embedding_distance.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "baselines/learned_ood.h"
#include "nn/threads.h"
#include "tests/baselines/test_data.h"

namespace fdb::baselines {
namespace {

core::MatrixF RandomMatrix(int rows, int cols, uint64_t seed, double scale = 1.0) {
  core::Rng rng(seed, "test-matrix");
  core::MatrixF m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = float(scale * rng.Normal());
  return m;
}

// Four points (+-a, 0), (0, +-b) rotated by theta and shifted by mu have mean mu and unbiased
// covariance R diag(2a^2/3, 2b^2/3) R^T: the Mahalanobis distance has a closed form.
TEST(Mahalanobis, RotatedTwoDimensionalGaussianClosedForm) {
  const double a = 2.0, b = 0.5, theta = 0.6, mx = 1.0, my = -2.0;
  const double c = std::cos(theta), s = std::sin(theta);
  core::MatrixF x(4, 2);
  const double pts[4][2] = {{a, 0}, {-a, 0}, {0, b}, {0, -b}};
  for (int i = 0; i < 4; ++i) {
    x(i, 0) = float(mx + c * pts[i][0] - s * pts[i][1]);
    x(i, 1) = float(my + s * pts[i][0] + c * pts[i][1]);
  }
  const Gaussian g = FitGaussian(x, 0.0);
  const double l1 = 2 * a * a / 3, l2 = 2 * b * b / 3;
  core::MatrixF q(3, 2);
  q << 1.0f, -2.0f, 3.0f, 0.5f, -1.0f, 1.0f;
  const Eigen::VectorXf d = MahalanobisDistance(g, q);
  for (int i = 0; i < 3; ++i) {
    const double dx = q(i, 0) - mx, dy = q(i, 1) - my;
    const double u = c * dx + s * dy, v = -s * dx + c * dy;  // R^T (q - mu)
    EXPECT_NEAR(d[i], std::sqrt(u * u / l1 + v * v / l2), 1e-4) << i;
  }
  // with the ridge the closed form uses l + reg
  const Gaussian gr = FitGaussian(x, 0.1);
  const double dx = q(1, 0) - mx, dy = q(1, 1) - my;
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  EXPECT_NEAR(MahalanobisDistance(gr, q)[1], std::sqrt(u * u / (l1 + 0.1) + v * v / (l2 + 0.1)), 1e-4);
}

TEST(Mahalanobis, SingularCovarianceUsesThePseudoInverse) {
  // points on the line y = x: variance 2/3 * 2 along (1, 1)/sqrt(2), none across
  core::MatrixF x(4, 2);
  x << -1, -1, 1, 1, -2, -2, 2, 2;
  const Gaussian g = FitGaussian(x, 0.0);
  const double var = (2.0 + 2.0 + 8.0 + 8.0) / 3.0;  // along the line, unbiased
  core::MatrixF q(1, 2);
  q << 3.0f, 1.0f;  // along: 4 / sqrt(2); across: ignored by the pseudo-inverse
  EXPECT_NEAR(MahalanobisDistance(g, q)[0], (4.0 / std::sqrt(2.0)) / std::sqrt(var), 1e-4);
}

TEST(Mahalanobis, ScorerContrastsTheTwoSets) {
  auto eps = testing::TinyData(14, 4, 5, false);
  Mahalanobis m;
  detector::FitOptions o;
  o.window = 3;
  m.Fit(testing::Ptrs(eps), o);
  PooledSets sets = PoolTrainSets(testing::Ptrs(eps), 3, "test");
  const core::MatrixF w = detector::PoolWindows(eps[0].embeddings, 3);
  const std::vector<float> s = m.ScoreWindows(w);
  const Eigen::VectorXf ds = MahalanobisDistance(FitGaussian(sets.success, 1e-4), w);
  const Eigen::VectorXf df = MahalanobisDistance(FitGaussian(sets.failure, 1e-4), w);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(s[i], ds[int(i)] - df[int(i)], 1e-4);
}

TEST(Knn, MatchesBruteForceAcrossBlocks) {
  const core::MatrixF q = RandomMatrix(37, 8, 1), r = RandomMatrix(301, 8, 2);
  for (int k : {1, 5, 10}) {
    const Eigen::VectorXf got = KnnCosineDistance(q, NormalizeRows(r), k, 64);
    for (int i = 0; i < q.rows(); ++i) {
      std::vector<double> d;
      for (int j = 0; j < r.rows(); ++j) {
        const Eigen::VectorXd a = q.row(i).cast<double>(), b = r.row(j).cast<double>();
        d.push_back(1.0 - a.dot(b) / (a.norm() * b.norm()));
      }
      std::sort(d.begin(), d.end());
      double want = 0;
      for (int j = 0; j < k; ++j) want += d[size_t(j)] / k;
      EXPECT_NEAR(got[i], want, 1e-5) << "k " << k << " query " << i;
    }
  }
}

TEST(Knn, KLargerThanTheSetIsClamped) {
  const core::MatrixF q = RandomMatrix(3, 4, 3), r = RandomMatrix(2, 4, 4);
  const Eigen::VectorXf a = KnnCosineDistance(q, NormalizeRows(r), 10), b = KnnCosineDistance(q, NormalizeRows(r), 2);
  EXPECT_TRUE(a.isApprox(b));
}

// ---- the pca-rerank index -------------------------------------------------------------------

// Clustered data like pooled policy embeddings: `clusters` centres in a `latent`-dimensional
// subspace of R^d (a fixed random map), points spread around their centre in that subspace,
// plus isotropic noise in all d dimensions. Rows of `rows` points, cluster i % clusters.
core::MatrixF Clustered(int rows, int d, int latent, int clusters, double spread, double noise,
                        uint64_t seed) {
  const core::MatrixF map = RandomMatrix(latent, d, 100, 1.0 / std::sqrt(double(latent)));
  const core::MatrixF centres = RandomMatrix(clusters, latent, 101);
  core::MatrixF z = RandomMatrix(rows, latent, seed, spread);
  for (int i = 0; i < rows; ++i) z.row(i) += centres.row(i % clusters);
  core::MatrixF x = z * map;
  x += RandomMatrix(rows, d, seed + 1, noise);
  return x;
}

Neighbours IndexSearch(const core::MatrixF& q, const core::MatrixF& r, int k, int rank, int c,
                       uint64_t seed = 1) {
  const core::MatrixF refs = NormalizeRows(r);
  core::Rng rng(seed, "test-index");
  const PcaRerankIndex index = BuildPcaRerankIndex(refs, rank, 1000, rng);
  return PcaRerankNeighbours(index, refs, NormalizeRows(q), k, c);
}

TEST(KnnIndex, AllCandidatesGiveTheExactNeighbours) {
  // 300 queries and 2500 references: several query blocks (256) and reference blocks (1024)
  const core::MatrixF q = RandomMatrix(300, 32, 11), r = RandomMatrix(2500, 32, 12);
  const Neighbours exact = ExactCosineNeighbours(NormalizeRows(q), NormalizeRows(r), 10);
  for (int c : {2500, 5000}) {
    const Neighbours got = IndexSearch(q, r, 10, 4, c);
    ASSERT_EQ(got.k, 10);
    ASSERT_EQ(got.queries(), 300);
    EXPECT_EQ(NeighbourRecall(got, exact), 1.0) << c;
    for (size_t i = 0; i < exact.index.size(); ++i) {
      EXPECT_EQ(got.index[i], exact.index[i]) << i;
      EXPECT_NEAR(got.similarity[i], exact.similarity[i], 1e-6) << i;
    }
    EXPECT_LT((MeanCosineDistance(got) - MeanCosineDistance(exact)).cwiseAbs().maxCoeff(), 1e-6);
  }
  // k larger than the set is clamped, as in the exact search
  EXPECT_EQ(IndexSearch(q.topRows(3), r.topRows(4), 10, 2, 1).k, 4);
}

TEST(KnnIndex, RankCoveringTheDataFindsTheExactNeighboursFromFewCandidates) {
  // rows in a 6-dimensional affine subspace far from the origin: the unit rows span 7
  // dimensions and their mean is large, so the scan is exact only with the mu.v column
  core::MatrixF r = RandomMatrix(3000, 6, 13) * RandomMatrix(6, 64, 14);
  core::MatrixF q = RandomMatrix(200, 6, 15) * RandomMatrix(6, 64, 14);
  const Eigen::RowVectorXf offset = 3.f * RandomMatrix(1, 64, 16).row(0);
  r.rowwise() += offset;
  q.rowwise() += offset;
  const Neighbours exact = ExactCosineNeighbours(NormalizeRows(q), NormalizeRows(r), 5);
  EXPECT_EQ(NeighbourRecall(IndexSearch(q, r, 5, 8, 10), exact), 1.0);
}

TEST(KnnIndex, HighRecallOnClusteredData) {
  // 4000 references and 200 queries in d = 256, 20 clusters in 32 latent dimensions plus noise
  // as large as the spread within a cluster: a 32-dimensional scan alone (candidates = k)
  // finds about 0.57 of the neighbours, its best 64 re-ranked about 0.985
  const core::MatrixF r = Clustered(4000, 256, 32, 20, 0.3, 0.5, 17);
  const core::MatrixF q = Clustered(200, 256, 32, 20, 0.3, 0.5, 18);
  const Neighbours exact = ExactCosineNeighbours(NormalizeRows(q), NormalizeRows(r), 10);
  const double recall = NeighbourRecall(IndexSearch(q, r, 10, 32, 64), exact);
  const double scan_only = NeighbourRecall(IndexSearch(q, r, 10, 32, 10), exact);
  EXPECT_GE(recall, 0.95);
  EXPECT_LT(scan_only, 0.8) << "the data should need the re-rank";
}

// the k-NN scorer: episodes of clustered windows of dim d
std::vector<core::Episode> ClusteredEpisodes(int n, int d, uint64_t seed) {
  std::vector<core::Episode> eps;
  for (int i = 0; i < n; ++i) {
    core::Episode e;
    e.id = i;
    e.success = i % 2 == 0;
    e.length = 40;
    e.embeddings = Clustered(40, d, 16, 8, 0.3, 0.2, seed + uint64_t(i) * 7);
    e.actions = core::MatrixF::Zero(40, 2);
    eps.push_back(std::move(e));
  }
  return eps;
}

TEST(KnnScorer, ExactModeIsTheBlockedSearch) {
  auto eps = testing::TinyData(14, 6, 31, false);
  detector::FitOptions o;
  o.window = 2;
  const PooledSets sets = PoolTrainSets(testing::Ptrs(eps), 2, "test");
  const core::MatrixF w = detector::PoolWindows(eps[3].embeddings, 2);
  for (const char* index : {"exact", "auto"}) {  // auto is exact for d <= 1024
    KnnConfig c;
    c.index = index;
    CosineKnn knn(c);
    knn.Fit(testing::Ptrs(eps), o);
    EXPECT_FALSE(knn.approximate());
    const std::vector<float> s = knn.ScoreWindows(w);
    const Eigen::VectorXf want = KnnCosineDistance(w, NormalizeRows(sets.success), 5) -
                                 KnnCosineDistance(w, NormalizeRows(sets.failure), 5);
    for (size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i], want[int(i)]) << index << " " << i;
  }
}

TEST(KnnScorer, IndexMatchesExactIsCausalAndIgnoresTheThreadCount) {
  const auto eps = ClusteredEpisodes(24, 128, 40);
  std::vector<const core::Episode*> train;
  for (int i = 0; i < 20; ++i) train.push_back(&eps[size_t(i)]);
  detector::FitOptions o;
  o.window = 1;
  o.seed = 9;
  KnnConfig ce, ci;
  ce.index = "exact";
  ci.index = "pca-rerank";
  ci.rank = 16;
  ci.candidates = 64;
  CosineKnn exact(ce), one(ci), two(ci);
  exact.Fit(train, o);
  one.Fit(train, o);
  o.threads = 2;
  two.Fit(train, o);
  EXPECT_TRUE(one.approximate());
  const int old = nn::SetThreads(1);
  std::vector<std::vector<float>> s1;
  for (int i = 20; i < 24; ++i) s1.push_back(one.Score(eps[size_t(i)]));
  nn::SetThreads(2);
  for (int i = 20; i < 24; ++i) {
    const std::vector<float> s2 = two.Score(eps[size_t(i)]), se = exact.Score(eps[size_t(i)]);
    const std::vector<float>& a = s1[size_t(i - 20)];
    ASSERT_EQ(a.size(), se.size());
    for (size_t t = 0; t < a.size(); ++t) {
      EXPECT_EQ(s2[t], a[t]) << "episode " << i << " window " << t;  // bit for bit
      EXPECT_NEAR(a[t], se[t], 1e-3) << "episode " << i << " window " << t;
    }
    // causal: changing windows 10.. leaves windows 0..9 as they were
    core::Episode changed = eps[size_t(i)];
    changed.embeddings.bottomRows(30).array() += 1.f;
    const std::vector<float> sc = two.Score(changed);
    for (size_t t = 0; t < 10; ++t) EXPECT_EQ(sc[t], s2[t]) << "episode " << i << " window " << t;
  }
  nn::SetThreads(old);
}

TEST(KnnScorer, BadConfigIsRejected) {
  const std::vector<nlohmann::json> bad = {{{"index", "hnsw"}}, {{"index", 3}},     {{"rank", 0}},
                                           {{"candidates", 0}},  {{"candidate", 64}}, {{"k", 0}}};
  for (const nlohmann::json& j : bad) {
    EXPECT_THROW(ConfigFromJson<KnnConfig>(j, "knn"), Error) << j.dump();
  }
  const KnnConfig c = ConfigFromJson<KnnConfig>({{"index", "pca-rerank"}, {"rank", 32}}, "knn");
  EXPECT_EQ(c.index, "pca-rerank");
  EXPECT_EQ(c.rank, 32);
  EXPECT_EQ(c.candidates, KnnConfig{}.candidates);
}


TEST(Pca, MatchesEigenSvdForBothSolvers) {
  core::MatrixF x = RandomMatrix(200, 10, 7);
  for (int j = 0; j < 10; ++j) x.col(j) *= float(10 - j);  // distinct variances
  x.rowwise() += Eigen::RowVectorXf::LinSpaced(10, 1, 5);
  const Eigen::MatrixXd xc = x.cast<double>().rowwise() - x.cast<double>().colwise().mean();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(xc, Eigen::ComputeThinV);
  for (const char* solver : {"exact", "randomized"}) {
    core::Rng rng(1, "test-pca");
    const Pca p = FitPca(x, 4, solver, rng);
    ASSERT_EQ(p.components.cols(), 4);
    EXPECT_TRUE(p.mean.isApprox(x.colwise().mean(), 1e-5f));
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(std::abs(p.components.col(c).cast<double>().dot(svd.matrixV().col(c))), 1.0, 1e-4)
          << solver << " component " << c;
  }
}

TEST(KMeans, FindsThreeSeparatedBlobs) {
  core::MatrixF x = RandomMatrix(90, 2, 9, 0.05);
  const float centres[3][2] = {{0, 0}, {5, 0}, {0, 5}};
  for (int i = 0; i < 90; ++i) {
    x(i, 0) += centres[i % 3][0];
    x(i, 1) += centres[i % 3][1];
  }
  core::Rng rng(2, "test-kmeans");
  const core::MatrixF c = KMeans(x, 3, 100, rng);
  for (const auto& ctr : centres) {
    double best = 1e9;
    for (int j = 0; j < 3; ++j) best = std::min(best, std::hypot(double(c(j, 0) - ctr[0]), double(c(j, 1) - ctr[1])));
    EXPECT_LT(best, 0.05);
  }
}

TEST(PcaKMeans, ScoreIsSuccessDistanceMinusFailureDistance) {
  auto eps = testing::TinyData(14, 6, 8, false);
  PcaKMeansConfig cfg;
  cfg.components = 3;
  cfg.clusters = 4;
  PcaKMeans m(cfg);
  detector::FitOptions o;
  o.window = 2;
  m.Fit(testing::Ptrs(eps), o);
  const core::MatrixF w = detector::PoolWindows(eps[1].embeddings, 2);
  const std::vector<float> s = m.ScoreWindows(w);
  const Eigen::VectorXf want = m.Distance(0, w) - m.Distance(1, w);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_FLOAT_EQ(s[i], want[int(i)]);
  EXPECT_TRUE((m.Distance(0, w).array() >= 0).all());
}

TEST(LearnedOod, TrainingLossFalls) {
  auto eps = testing::TinyData(14, 6, 9, false);
  LearnedOodConfig c;
  c.hidden = 16;
  c.output = 8;
  c.epochs = 150;
  c.batch_size = 32;
  detector::FitOptions o;
  o.window = 2;
  Rnd rnd(c);
  rnd.Fit(testing::Ptrs(eps), o);
  LogpZO lz(c);
  lz.Fit(testing::Ptrs(eps), o);
  for (int s = 0; s < 2; ++s) {
    EXPECT_LT(rnd.losses(s).back(), 0.5 * rnd.losses(s).front()) << "rnd set " << s;
    // the flow-matching loss is noisy (random t and eps): compare the first and last 5 epochs
    const auto& l = lz.losses(s);
    double first = 0, last = 0;
    for (int e = 0; e < 10; ++e) first += l[size_t(e)] / 10, last += l[l.size() - 1 - size_t(e)] / 10;
    EXPECT_LT(last, first) << "logpzo set " << s;
  }
}

TEST(ContrastScorer, BadInputNamesTheProblem) {
  auto eps = testing::TinyData(10, 4, 2, false);
  std::vector<core::Episode> succ;
  for (const auto& e : eps)
    if (e.success) succ.push_back(e);
  Mahalanobis m;
  detector::FitOptions o;
  try {
    m.Fit(testing::Ptrs(succ), o);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no failed episodes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(m.Score(eps[0]), Error);  // not fitted
  m.Fit(testing::Ptrs(eps), o);
  core::Episode wrong = eps[0];
  wrong.embeddings = core::MatrixF::Ones(5, 3);
  try {
    m.Score(wrong);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("embedding dim 3"), std::string::npos) << e.what();
  }
  core::Episode nan = eps[0];
  nan.embeddings(2, 1) = std::nanf("");
  try {
    m.Score(nan);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  std::vector<core::Episode> mixed = eps;
  mixed[1].embeddings = core::MatrixF::Ones(8, 5);
  EXPECT_THROW(m.Fit(testing::Ptrs(mixed), o), Error);
}

}  // namespace
}  // namespace fdb::baselines
