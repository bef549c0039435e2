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

namespace {
// Runs f(i) for i in [0, n) on `threads` OpenMP threads (serially without OpenMP). Inside a
// parallel region Eigen's products run on the calling thread, so each f(i) computes the same
// bits whatever the thread count; the partitions (the i) must not depend on it either.
template <class F>
void ParallelFor(int64_t n, int threads, const F& f) {
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
#endif
  for (int64_t i = 0; i < n; ++i) f(i);
}

int64_t NumBlocks(int64_t n, int64_t block) { return (n + block - 1) / block; }

struct Candidate {
  float sim;
  int32_t index;
};
// a ranks before b: more similar, then the lower index
bool Better(const Candidate& a, const Candidate& b) {
  return a.sim > b.sim || (a.sim == b.sim && a.index < b.index);
}
}  // namespace

Eigen::VectorXf MeanCosineDistance(const Neighbours& nb) {
  const int64_t m = nb.queries();
  Eigen::VectorXf out(m);
  for (int64_t i = 0; i < m; ++i) {
    double sum = 0;
    for (int j = 0; j < nb.k; ++j) sum += 1.0 - double(nb.similarity[size_t(i * nb.k + j)]);
    out[i] = float(sum / nb.k);
  }
  return out;
}

double NeighbourRecall(const Neighbours& approx, const Neighbours& exact) {
  FDB_CHECK(approx.k == exact.k && approx.queries() == exact.queries());
  const int64_t m = exact.queries();
  if (m == 0) return 1.0;
  int64_t found = 0;
  for (int64_t i = 0; i < m; ++i) {
    const auto first = approx.index.begin() + i * approx.k, last = first + approx.k;
    for (int j = 0; j < exact.k; ++j)
      found += std::find(first, last, exact.index[size_t(i * exact.k + j)]) != last;
  }
  return double(found) / double(m * exact.k);
}

Neighbours ExactCosineNeighbours(const core::MatrixF& q, const core::MatrixF& refs_unit, int k,
                                 int block) {
  FDB_CHECK(q.cols() == refs_unit.cols() && refs_unit.rows() > 0 && k >= 1 && block >= 1);
  const int64_t m = q.rows(), n = refs_unit.rows();
  k = int(std::min<int64_t>(k, n));
  Neighbours nb;
  nb.k = k;
  // row i: the k largest similarities of query i so far, descending, and their references
  nb.similarity.assign(size_t(m * k), -std::numeric_limits<float>::infinity());
  nb.index.assign(size_t(m * k), -1);
  core::MatrixF sim;
  for (int64_t start = 0; start < n; start += block) {
    const int64_t b = std::min<int64_t>(block, n - start);
    sim.resize(m, b);
    sim.noalias() = q * refs_unit.middleRows(start, b).transpose();
    for (int64_t i = 0; i < m; ++i) {
      float* top = nb.similarity.data() + i * k;
      int32_t* idx = nb.index.data() + i * k;
      const float* row = sim.data() + i * b;
      for (int64_t j = 0; j < b; ++j) {
        const float s = row[j];
        if (s <= top[k - 1]) continue;
        int pos = k - 1;
        while (pos > 0 && top[pos - 1] < s) {
          top[pos] = top[pos - 1];
          idx[pos] = idx[pos - 1];
          --pos;
        }
        top[pos] = s;
        idx[pos] = int32_t(start + j);
      }
    }
  }
  return nb;
}

Eigen::VectorXf KnnCosineDistance(const core::MatrixF& queries, const core::MatrixF& refs_unit,
                                  int k, int block) {
  return MeanCosineDistance(ExactCosineNeighbours(NormalizeRows(queries), refs_unit, k, block));
}

PcaRerankIndex BuildPcaRerankIndex(const core::MatrixF& refs_unit, int rank, int sample_rows,
                                   core::Rng& rng) {
  FDB_CHECK(refs_unit.rows() > 0 && rank >= 1 && sample_rows >= 1);
  const int64_t n = refs_unit.rows();
  PcaRerankIndex index;
  if (n <= sample_rows) {
    index.pca = FitPca(refs_unit, rank, "auto", rng);
  } else {
    // a uniform sample without replacement (partial Fisher-Yates), kept in row order
    std::vector<int64_t> rows(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) rows[size_t(i)] = i;
    for (int64_t i = 0; i < sample_rows; ++i) {
      const int64_t j = i + int64_t(rng.NextU64() % uint64_t(n - i));
      std::swap(rows[size_t(i)], rows[size_t(j)]);
    }
    std::sort(rows.begin(), rows.begin() + sample_rows);
    core::MatrixF sample(sample_rows, refs_unit.cols());
    for (int64_t i = 0; i < sample_rows; ++i) sample.row(i) = refs_unit.row(rows[size_t(i)]);
    index.pca = FitPca(sample, rank, "auto", rng);
  }
  // reduced rows [(v - mu) P, mu.v], projected in blocks to bound the temporary
  const int r = int(index.pca.components.cols());
  index.reduced.resize(n, r + 1);
  constexpr int64_t kBlock = 4096;
  for (int64_t i0 = 0; i0 < n; i0 += kBlock) {
    const int64_t len = std::min(kBlock, n - i0);
    index.reduced.block(i0, 0, len, r).noalias() =
        (refs_unit.middleRows(i0, len).rowwise() - index.pca.mean) * index.pca.components;
    index.reduced.block(i0, r, len, 1).noalias() =
        refs_unit.middleRows(i0, len) * index.pca.mean.transpose();
  }
  return index;
}

Neighbours PcaRerankNeighbours(const PcaRerankIndex& index, const core::MatrixF& refs_unit,
                               const core::MatrixF& q, int k, int candidates) {
  const int64_t m = q.rows(), n = refs_unit.rows();
  const int r = int(index.pca.components.cols());
  FDB_CHECK(n > 0 && k >= 1 && candidates >= 1 && q.cols() == refs_unit.cols() &&
            index.reduced.rows() == n && index.reduced.cols() == r + 1);
  k = int(std::min<int64_t>(k, n));
  const int64_t c = std::min<int64_t>(std::max(candidates, k), n);
  const int threads = std::max(1, nn::Threads());
  // fixed partitions (never derived from the thread count): queries projected 32 at a time,
  // scanned 256 at a time against 1024 references per product
  constexpr int64_t kProjectRows = 32, kQueryBlock = 256, kRefBlock = 1024;

  // queries in the scan's coordinates [(u - mu) P, 1]
  core::MatrixF zq(m, r + 1);
  ParallelFor(NumBlocks(m, kProjectRows), threads, [&](int64_t b) {
    const int64_t i0 = b * kProjectRows, len = std::min(kProjectRows, m - i0);
    zq.block(i0, 0, len, r).noalias() =
        (q.middleRows(i0, len).rowwise() - index.pca.mean) * index.pca.components;
    zq.block(i0, r, len, 1).setOnes();
  });

  Neighbours nb;
  nb.k = k;
  nb.index.resize(size_t(m * k));
  nb.similarity.resize(size_t(m * k));
  core::MatrixF approx;
  for (int64_t q0 = 0; q0 < m; q0 += kQueryBlock) {
    const int64_t qb = std::min(kQueryBlock, m - q0);
    // approximate similarities of the block against every reference (up to a per-query constant)
    approx.resize(qb, n);
    ParallelFor(NumBlocks(n, kRefBlock), threads, [&](int64_t b) {
      const int64_t j0 = b * kRefBlock, len = std::min(kRefBlock, n - j0);
      approx.block(0, j0, qb, len).noalias() =
          zq.middleRows(q0, qb) * index.reduced.middleRows(j0, len).transpose();
    });
    ParallelFor(qb, threads, [&](int64_t i) {
      // the c best of the scan: a heap whose front is the worst kept; references come in
      // increasing index, so a newcomer must be strictly more similar to displace it
      std::vector<Candidate> heap;
      heap.reserve(size_t(c));
      const float* row = approx.data() + i * n;
      for (int64_t j = 0; j < n; ++j) {
        if (int64_t(heap.size()) < c) {
          heap.push_back({row[j], int32_t(j)});
          std::push_heap(heap.begin(), heap.end(), Better);
        } else if (row[j] > heap.front().sim) {
          std::pop_heap(heap.begin(), heap.end(), Better);
          heap.back() = {row[j], int32_t(j)};
          std::push_heap(heap.begin(), heap.end(), Better);
        }
      }
      // re-rank with the exact similarity in the full dimension
      const auto u = q.row(q0 + i);
      for (Candidate& cand : heap) cand.sim = refs_unit.row(cand.index).dot(u);
      std::partial_sort(heap.begin(), heap.begin() + k, heap.end(), Better);
      for (int j = 0; j < k; ++j) {
        nb.index[size_t((q0 + i) * k + j)] = heap[size_t(j)].index;
        nb.similarity[size_t((q0 + i) * k + j)] = heap[size_t(j)].sim;
      }
    });
  }
  return nb;
}

void CosineKnn::FitSets(const PooledSets& sets, const detector::FitOptions& options) {
  refs_[0] = NormalizeRows(sets.success);
  refs_[1] = NormalizeRows(sets.failure);
  approximate_ =
      config_.index == "pca-rerank" || (config_.index == "auto" && sets.dim > kKnnIndexDim);
  index_[0] = index_[1] = PcaRerankIndex{};
  if (!approximate_) return;
  // one set per thread, each built serially: the same bits for any thread count
  ParallelFor(2, std::max(1, options.threads), [&](int64_t s) {
    core::Rng rng(options.seed, "knn-pca", uint64_t(s));
    index_[s] = BuildPcaRerankIndex(refs_[s], config_.rank, kKnnPcaSampleRows, rng);
  });
}

Neighbours CosineKnn::Search(int set, const core::MatrixF& w) const {
  const core::MatrixF q = NormalizeRows(w);
  if (approximate_)
    return PcaRerankNeighbours(index_[set], refs_[set], q, config_.k, config_.candidates);
  return ExactCosineNeighbours(q, refs_[set], config_.k);
}

Eigen::VectorXf CosineKnn::Distance(int set, const core::MatrixF& w) const {
  return MeanCosineDistance(Search(set, w));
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
    // l is at most p + 10 rows: Jacobi on that small side is accurate and fast, and this file
    // compiles in about half BDCSVD's time (46.6 against 86.4 s, AMD EPYC Zen 5)
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(b, Eigen::ComputeThinV);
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
