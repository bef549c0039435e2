#include "baselines/embedding_distance.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "nn/threads.h"

namespace fdb::baselines {

// ---- contrast base -------------------------------------------------------------------------

void ContrastScorer::Fit(const std::vector<const core::Episode*>& train,
                         const detector::FitOptions& options) {
  Require(options.window >= 1, Name(), "window must be >= 1");
  window_ = options.window;
  PooledSets sets = PoolTrainSets(train, window_, Name());
  const int old = nn::SetThreads(std::max(1, options.threads));
  try {
    FitSets(sets, options);
  } catch (...) {
    nn::SetThreads(old);
    throw;
  }
  nn::SetThreads(old);
  dim_ = sets.dim;
}

std::vector<float> ContrastScorer::ScoreWindows(const core::MatrixF& windows) const {
  Require(fitted(), Name(), "Score called before Fit");
  Require(windows.cols() == dim_, Name(),
          "windows have dim " + std::to_string(windows.cols()) + ", the fitted model expects " +
              std::to_string(dim_));
  Require(windows.allFinite(), Name(), "non-finite embedding windows");
  const Eigen::VectorXf s = Distance(0, windows) - Distance(1, windows);
  return std::vector<float>(s.data(), s.data() + s.size());
}

std::vector<float> ContrastScorer::Score(const core::Episode& episode) const {
  Require(fitted(), Name(), "Score called before Fit");
  return ScoreWindows(PoolEpisode(episode, window_, dim_, Name()));
}

// ---- Gaussian / Mahalanobis ------------------------------------------------------------------

namespace {
// unbiased covariance of the rows of x around `mean`, in double
Eigen::MatrixXd Covariance(const core::MatrixF& x, const Eigen::RowVectorXf& mean) {
  const int64_t n = x.rows(), d = x.cols();
  const double denom = n > 1 ? double(n - 1) : 1.0;
  Eigen::MatrixXd c;
  if (double(n) * double(d) * double(d) < 2e9) {
    const MatrixD xc = x.cast<double>().rowwise() - mean.cast<double>();
    c = (xc.transpose() * xc) / denom;
  } else {
    // large sets (27k x 4096): a float GEMM of the centred data, accumulated to double after
    const core::MatrixF xc = x.rowwise() - mean;
    Eigen::MatrixXf cf = Eigen::MatrixXf::Zero(d, d);
    cf.selfadjointView<Eigen::Lower>().rankUpdate(xc.transpose());
    cf.triangularView<Eigen::StrictlyUpper>() = cf.transpose();
    c = cf.cast<double>() / denom;
  }
  return c;
}
}  // namespace

Gaussian FitGaussian(const core::MatrixF& x, double reg) {
  FDB_CHECK(x.rows() > 0 && x.cols() > 0);
  Gaussian g;
  g.mean = x.colwise().mean();
  Eigen::MatrixXd a = Covariance(x, g.mean);
  a.diagonal().array() += reg;
  const int d = int(a.rows());
  Eigen::LLT<Eigen::MatrixXd> llt(a);
  Eigen::MatrixXd w;
  if (llt.info() == Eigen::Success) {
    // a = L L^T, a^-1 = L^-T L^-1: d^2 = || r L^-T ||^2 for a row r
    Eigen::MatrixXd linv = Eigen::MatrixXd::Identity(d, d);
    llt.matrixL().solveInPlace(linv);
    w = linv.transpose();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a);
    const Eigen::VectorXd& ev = es.eigenvalues();
    const double cut = 1e-10 * std::max(ev.maxCoeff(), 0.0);
    Eigen::VectorXd s(d);
    for (int i = 0; i < d; ++i) s[i] = ev[i] > cut && ev[i] > 0 ? 1.0 / std::sqrt(ev[i]) : 0.0;
    w = es.eigenvectors() * s.asDiagonal();
  }
  g.whiten = w.cast<float>();
  return g;
}

Eigen::VectorXf MahalanobisDistance(const Gaussian& g, const core::MatrixF& x) {
  const core::MatrixF y = (x.rowwise() - g.mean) * g.whiten;
  return y.rowwise().norm();
}

void Mahalanobis::FitSets(const PooledSets& sets, const detector::FitOptions&) {
  g_[0] = FitGaussian(sets.success, config_.reg);
  g_[1] = FitGaussian(sets.failure, config_.reg);
}

Eigen::VectorXf Mahalanobis::Distance(int set, const core::MatrixF& w) const {
  return MahalanobisDistance(g_[set], w);
}

// ---- cosine k-NN -----------------------------------------------------------------------------

core::MatrixF NormalizeRows(const core::MatrixF& x) {
  core::MatrixF y = x;
  for (int64_t i = 0; i < y.rows(); ++i) {
    const float n = y.row(i).norm();
    if (n < 1e-12f)
      y.row(i).setZero();
    else
      y.row(i) /= n;
  }
  return y;
}

Eigen::VectorXf KnnCosineDistance(const core::MatrixF& queries, const core::MatrixF& refs_unit,
                                  int k, int block) {
  FDB_CHECK(queries.cols() == refs_unit.cols() && refs_unit.rows() > 0 && k >= 1 && block >= 1);
  const int64_t m = queries.rows(), n = refs_unit.rows();
  k = int(std::min<int64_t>(k, n));
  const core::MatrixF q = NormalizeRows(queries);
  // best[i * k + j]: the k largest similarities of query i so far, descending
  std::vector<float> best(size_t(m * k), -std::numeric_limits<float>::infinity());
  core::MatrixF sim;
  for (int64_t start = 0; start < n; start += block) {
    const int64_t b = std::min<int64_t>(block, n - start);
    sim.resize(m, b);
    sim.noalias() = q * refs_unit.middleRows(start, b).transpose();
    for (int64_t i = 0; i < m; ++i) {
      float* top = best.data() + i * k;
      const float* row = sim.data() + i * b;
      for (int64_t j = 0; j < b; ++j) {
        const float s = row[j];
        if (s <= top[k - 1]) continue;
        int pos = k - 1;
        while (pos > 0 && top[pos - 1] < s) {
          top[pos] = top[pos - 1];
          --pos;
        }
        top[pos] = s;
      }
    }
  }
  Eigen::VectorXf out(m);
  for (int64_t i = 0; i < m; ++i) {
    double sum = 0;
    for (int j = 0; j < k; ++j) sum += 1.0 - double(best[size_t(i * k + j)]);
    out[i] = float(sum / k);
  }
  return out;
}

void CosineKnn::FitSets(const PooledSets& sets, const detector::FitOptions&) {
  refs_[0] = NormalizeRows(sets.success);
  refs_[1] = NormalizeRows(sets.failure);
}

Eigen::VectorXf CosineKnn::Distance(int set, const core::MatrixF& w) const {
  return KnnCosineDistance(w, refs_[set], config_.k);
}

// ---- PCA and k-means -------------------------------------------------------------------------

namespace {
void FixSigns(core::MatrixF& c) {
  for (int j = 0; j < c.cols(); ++j) {
    Eigen::Index i;
    c.col(j).cwiseAbs().maxCoeff(&i);
    if (c(i, j) < 0) c.col(j) *= -1.f;
  }
}
Eigen::MatrixXd Orthonormal(const Eigen::MatrixXd& y) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(y);
  return qr.householderQ() * Eigen::MatrixXd::Identity(y.rows(), y.cols());
}
}  // namespace

Pca FitPca(const core::MatrixF& x, int p, const std::string& solver, core::Rng& rng) {
  FDB_CHECK(x.rows() > 0 && x.cols() > 0 && p >= 1);
  const int d = int(x.cols());
  p = std::min<int>(p, std::min<int64_t>(d, x.rows()));
  Pca pca;
  pca.mean = x.colwise().mean();
  const bool exact = solver == "exact" || (solver == "auto" && d <= 1024);
  if (exact) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Covariance(x, pca.mean));
    // eigenvalues ascending: the last p columns, reversed
    pca.components = es.eigenvectors().rightCols(p).rowwise().reverse().cast<float>();
  } else {
    FDB_CHECK(solver == "randomized" || solver == "auto");
    const core::MatrixF xc = x.rowwise() - pca.mean;
    const int l = std::min(d, p + 10);
    Eigen::MatrixXf omega(d, l);
    for (int j = 0; j < l; ++j)
      for (int i = 0; i < d; ++i) omega(i, j) = float(rng.Normal());
    Eigen::MatrixXd q = Orthonormal((xc * omega).cast<double>());
    for (int it = 0; it < 4; ++it) {
      const Eigen::MatrixXd z = Orthonormal((xc.transpose() * q.cast<float>()).cast<double>());
      q = Orthonormal((xc * z.cast<float>()).cast<double>());
    }
    const Eigen::MatrixXd b = (q.cast<float>().transpose() * xc).cast<double>();  // [l, d]
    Eigen::BDCSVD<Eigen::MatrixXd> svd(b, Eigen::ComputeThinV);
    pca.components = svd.matrixV().leftCols(p).cast<float>();
  }
  FixSigns(pca.components);
  return pca;
}

core::MatrixF Project(const Pca& pca, const core::MatrixF& x) {
  return (x.rowwise() - pca.mean) * pca.components;
}

Eigen::MatrixXf SquaredDistances(const core::MatrixF& x, const core::MatrixF& c) {
  Eigen::MatrixXf d2 = -2.f * (x * c.transpose());
  d2.colwise() += x.rowwise().squaredNorm();
  d2.rowwise() += c.rowwise().squaredNorm().transpose();
  return d2.cwiseMax(0.f);
}

core::MatrixF KMeans(const core::MatrixF& x, int k, int iterations, core::Rng& rng) {
  const int64_t n = x.rows();
  FDB_CHECK(n > 0 && k >= 1);
  k = int(std::min<int64_t>(k, n));
  core::MatrixF c(k, x.cols());
  // k-means++ seeding: the next centre is drawn with probability proportional to D^2
  c.row(0) = x.row(rng.UniformInt(0, int(n - 1)));
  Eigen::VectorXd dmin = (x.rowwise() - c.row(0)).rowwise().squaredNorm().cast<double>();
  for (int j = 1; j < k; ++j) {
    const double total = dmin.sum();
    int64_t pick = 0;
    if (total > 0) {
      double r = rng.Uniform() * total, acc = 0;
      pick = n - 1;
      for (int64_t i = 0; i < n; ++i) {
        acc += dmin[i];
        if (acc > r) {
          pick = i;
          break;
        }
      }
    } else {
      pick = rng.UniformInt(0, int(n - 1));
    }
    c.row(j) = x.row(pick);
    dmin = dmin.cwiseMin((x.rowwise() - c.row(j)).rowwise().squaredNorm().cast<double>());
  }
  // Lloyd iterations
  std::vector<int> assign(size_t(n), -1);
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXf d2 = SquaredDistances(x, c);
    bool changed = false;
    for (int64_t i = 0; i < n; ++i) {
      Eigen::Index a;
      d2.row(i).minCoeff(&a);
      if (assign[size_t(i)] != int(a)) changed = true;
      assign[size_t(i)] = int(a);
    }
    if (!changed) break;
    MatrixD sum = MatrixD::Zero(k, x.cols());
    std::vector<int64_t> count(size_t(k), 0);
    for (int64_t i = 0; i < n; ++i) {
      sum.row(assign[size_t(i)]) += x.row(i).cast<double>();
      ++count[size_t(assign[size_t(i)])];
    }
    for (int j = 0; j < k; ++j)  // an empty cluster keeps its centre
      if (count[size_t(j)] > 0) c.row(j) = (sum.row(j) / double(count[size_t(j)])).cast<float>();
  }
  return c;
}

void PcaKMeans::FitSets(const PooledSets& sets, const detector::FitOptions& options) {
  const core::MatrixF* x[2] = {&sets.success, &sets.failure};
  for (int s = 0; s < 2; ++s) {
    core::Rng pca_rng(options.seed, "pca-kmeans-pca", uint64_t(s));
    core::Rng km_rng(options.seed, "pca-kmeans-kmeans", uint64_t(s));
    pca_[s] = FitPca(*x[s], config_.components, config_.solver, pca_rng);
    centroids_[s] = KMeans(Project(pca_[s], *x[s]), config_.clusters, config_.iterations, km_rng);
  }
}

Eigen::VectorXf PcaKMeans::Distance(int set, const core::MatrixF& w) const {
  return SquaredDistances(Project(pca_[set], w), centroids_[set]).rowwise().minCoeff().cwiseSqrt();
}

}  // namespace fdb::baselines
