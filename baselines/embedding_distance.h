// OOD baselines on embeddings, contrasted between the two training sets (paper appendix D.1):
//   s_t = d(h_t, H_succ) - d(h_t, H_fail),
// with h_t the window-pooled embedding of window t (the same windows as Hide-and-Seek) and
// H_succ / H_fail the pooled windows of the successful / failed training episodes. Each window
// is scored on its own, so the scores are causal. This file holds the contrast base class, the
// embedding-distance methods (Mahalanobis, cosine k-NN, PCA-KMeans) and their numerics.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "baselines/common.h"
#include "core/random.h"
#include "detector/scorer.h"

namespace fdb::baselines {

// Fit pools the training episodes into the two sets and hands them to FitSets; Score pools an
// episode and returns Distance(success) - Distance(failure) per window.
class ContrastScorer : public detector::FailureScorer {
 public:
  void Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) final;
  std::vector<float> Score(const core::Episode& episode) const final;
  // Scores of already pooled windows [n, d].
  std::vector<float> ScoreWindows(const core::MatrixF& windows) const;
  // Distance of each row of `windows` to set 0 (successes) or 1 (failures).
  virtual Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const = 0;
  int dim() const { return dim_; }
  bool fitted() const { return dim_ > 0; }

 protected:
  virtual void FitSets(const PooledSets& sets, const detector::FitOptions& options) = 0;

 private:
  int window_ = 1, dim_ = 0;
};

// ---- numerics (public for tests and benchmarks) ---------------------------------------------

// Gaussian with a whitening matrix: d(x) = || (x - mean) W ||, W W^T = (Cov + reg I)^+.
// Cov is the unbiased sample covariance (1 / (n - 1); 1 / n for a single row). W comes from a
// Cholesky factor when Cov + reg I is positive definite, otherwise from an eigendecomposition
// with eigenvalues below 1e-10 * max dropped (the pseudo-inverse).
struct Gaussian {
  Eigen::RowVectorXf mean;
  core::MatrixF whiten;  // [d, d]
};
Gaussian FitGaussian(const core::MatrixF& x, double reg);
Eigen::VectorXf MahalanobisDistance(const Gaussian& g, const core::MatrixF& x);

// Principal components: mean [d] and the top-p directions as columns of `components` [d, p],
// ordered by decreasing variance, each with its largest-magnitude entry positive.
// solver "exact": eigendecomposition of the covariance (double); "randomized": subspace
// iteration (p + 10 columns, 4 power iterations, Halko et al. 2011) seeded by `rng`; "auto":
// exact up to d = 1024, randomized above.
struct Pca {
  Eigen::RowVectorXf mean;
  core::MatrixF components;
};
Pca FitPca(const core::MatrixF& x, int p, const std::string& solver, core::Rng& rng);
core::MatrixF Project(const Pca& pca, const core::MatrixF& x);  // (x - mean) components

// Rows scaled to unit L2 norm (rows of norm < 1e-12 are left at zero).
core::MatrixF NormalizeRows(const core::MatrixF& x);

// The k nearest references of each query by cosine similarity, most similar first (equal
// similarities: lower reference index first). Row i is entries [i k, (i + 1) k).
struct Neighbours {
  int k = 0;
  std::vector<int32_t> index;     // [queries x k] reference rows
  std::vector<float> similarity;  // [queries x k] cosine similarities
  int64_t queries() const { return k > 0 ? int64_t(index.size()) / k : 0; }
};
// Mean cosine distance (1 - similarity, summed in double) of each query to its neighbours.
Eigen::VectorXf MeanCosineDistance(const Neighbours& nb);
// Fraction of the exact neighbour indices that `approx` found too (recall@k, over all queries).
double NeighbourRecall(const Neighbours& approx, const Neighbours& exact);

// Exact search. Both inputs must have unit rows (NormalizeRows). Blocked GEMMs of the queries
// against `block` reference rows at a time keep memory at O(queries x block); a k-element
// insertion list per query keeps the best. k is clamped to the number of references.
Neighbours ExactCosineNeighbours(const core::MatrixF& queries_unit, const core::MatrixF& refs_unit,
                                 int k, int block = 4096);
// Mean cosine distance (1 - cos) of each query to its k nearest references, exactly:
// MeanCosineDistance(ExactCosineNeighbours(NormalizeRows(queries), refs_unit, k, block)).
Eigen::VectorXf KnnCosineDistance(const core::MatrixF& queries, const core::MatrixF& refs_unit,
                                  int k, int block = 4096);

// Approximate search ("pca-rerank"). For unit vectors u = mu + a and v = mu + c (mu the mean
// of the indexed rows), u.v = a.c + mu.v + (terms of u alone), and a.c ~ (a P).(c P) with P the
// top-r principal directions. So a query is scanned against every reference in r + 1
// dimensions (one GEMM against `reduced`, whose rows are [(v - mu) P, mu.v]), the best
// `candidates` of that scan are re-ranked with their exact similarity in the full dimension,
// and the best k of those are returned. With candidates >= n the result is the exact one.
struct PcaRerankIndex {
  Pca pca;                // r components, fitted on at most `sample_rows` indexed rows
  core::MatrixF reduced;  // [n, r + 1]
};
// `refs_unit` must have unit rows; rank is clamped to d and to the sample; the sample is drawn
// without replacement from `rng` (all rows when n <= sample_rows).
PcaRerankIndex BuildPcaRerankIndex(const core::MatrixF& refs_unit, int rank, int sample_rows,
                                   core::Rng& rng);
// `refs_unit` must be the matrix the index was built on (the re-rank reads its float32 rows).
// candidates is raised to k and clamped to n. Every product runs single-threaded on a fixed
// partition of the queries and references, the partitions spread over nn::Threads() OpenMP
// threads, so the result does not depend on the thread count.
Neighbours PcaRerankNeighbours(const PcaRerankIndex& index, const core::MatrixF& refs_unit,
                               const core::MatrixF& queries_unit, int k, int candidates);

// Lloyd's k-means with k-means++ seeding from `rng`; stops when no assignment changes or after
// `iterations`. K is clamped to the number of rows. Returns the centroids [K, p].
core::MatrixF KMeans(const core::MatrixF& x, int k, int iterations, core::Rng& rng);
// Squared Euclidean distances of each row to each centroid [n, K], via one GEMM.
Eigen::MatrixXf SquaredDistances(const core::MatrixF& x, const core::MatrixF& centroids);

// ---- methods ---------------------------------------------------------------------------------

struct MahalanobisConfig {
  double reg = 1e-4;  // ridge added to the covariance
  template <class V>
  void Visit(V&& v) { v("reg", reg); }
  void Validate(const std::string& m) const { Require(reg >= 0, m, "reg must be >= 0"); }
};

class Mahalanobis : public ContrastScorer {
 public:
  explicit Mahalanobis(MahalanobisConfig c = {}) : config_(c) {}
  std::string Name() const override { return "mahalanobis"; }
  Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const override;

 protected:
  void FitSets(const PooledSets& sets, const detector::FitOptions& options) override;

 private:
  MahalanobisConfig config_;
  Gaussian g_[2];
};

struct KnnConfig {
  int k = 5;                   // neighbours averaged
  std::string index = "auto";  // exact, pca-rerank, or auto: pca-rerank when d > 1024
  int rank = 128;              // pca-rerank: PCA dimensions of the scan (clamped to d)
  int candidates = 64;         // pca-rerank: scan results re-ranked exactly, per query (>= k)
  template <class V>
  void Visit(V&& v) {
    v("k", k);
    v("index", index);
    v("rank", rank);
    v("candidates", candidates);
  }
  void Validate(const std::string& m) const {
    Require(k >= 1, m, "k must be >= 1");
    Require(index == "auto" || index == "exact" || index == "pca-rerank", m,
            "index must be auto, exact or pca-rerank");
    Require(rank >= 1, m, "rank must be >= 1");
    Require(candidates >= 1, m, "candidates must be >= 1");
  }
};

// Exact search below kKnnIndexDim, the pca-rerank index above it (index "auto").
inline constexpr int kKnnIndexDim = 1024;
// Rows the pca-rerank PCA is fitted on, at most (drawn with core::Rng(seed, "knn-pca", set)).
inline constexpr int kKnnPcaSampleRows = 8192;

class CosineKnn : public ContrastScorer {
 public:
  explicit CosineKnn(KnnConfig c = {}) : config_(c) {}
  std::string Name() const override { return "knn"; }
  Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const override;
  // Neighbours of `windows` in set 0 (successes) or 1 (failures), with the fitted index.
  Neighbours Search(int set, const core::MatrixF& windows) const;
  // True when Fit chose the pca-rerank index (config "pca-rerank", or "auto" and d > 1024).
  bool approximate() const { return approximate_; }
  const KnnConfig& config() const { return config_; }
  // Unit-normalised training windows of a set, float32 row-major [n, d].
  const core::MatrixF& refs(int set) const { return refs_[set]; }

 protected:
  void FitSets(const PooledSets& sets, const detector::FitOptions& options) override;

 private:
  KnnConfig config_;
  bool approximate_ = false;
  core::MatrixF refs_[2];
  PcaRerankIndex index_[2];
};

struct PcaKMeansConfig {
  int components = 64;       // p, clamped to min(d, n)
  int clusters = 32;         // K, clamped to n
  int iterations = 100;      // Lloyd iterations at most
  std::string solver = "auto";  // PCA solver: auto, exact, randomized
  template <class V>
  void Visit(V&& v) {
    v("components", components);
    v("clusters", clusters);
    v("iterations", iterations);
    v("solver", solver);
  }
  void Validate(const std::string& m) const {
    Require(components >= 1, m, "components must be >= 1");
    Require(clusters >= 1, m, "clusters must be >= 1");
    Require(iterations >= 1, m, "iterations must be >= 1");
    Require(solver == "auto" || solver == "exact" || solver == "randomized", m,
            "solver must be auto, exact or randomized");
  }
};

// Each set has its own PCA and centroids; a query is projected with the PCA of the set it is
// compared against.
class PcaKMeans : public ContrastScorer {
 public:
  explicit PcaKMeans(PcaKMeansConfig c = {}) : config_(c) {}
  std::string Name() const override { return "pca-kmeans"; }
  Eigen::VectorXf Distance(int set, const core::MatrixF& windows) const override;

 protected:
  void FitSets(const PooledSets& sets, const detector::FitOptions& options) override;

 private:
  PcaKMeansConfig config_;
  Pca pca_[2];
  core::MatrixF centroids_[2];
};

}  // namespace fdb::baselines
