// Multi-sampling baselines (paper appendix D.2) on the N sampled actions or action chunks of
// each policy inference (Episode::samples [M, N, H, A] with inference_steps [M]).
// Each inference m yields one value u_m from its own samples (and, for STAC, those of the
// inference before it). Step t holds the value of the latest inference at or before t
// (0 before the first one), and a window's score is the mean over its steps (HoldInferences +
// PoolSteps in common.h): the windows are the Hide-and-Seek windows, and causal.
// A sample is the flattened chunk (H * A values) unless a method says otherwise.
#pragma once

#include <string>
#include <vector>

#include "baselines/common.h"
#include "detector/scorer.h"

namespace fdb::baselines {

// ---- numerics (public for tests and benchmarks); points are rows ------------------------------

enum class Linkage { kSingle, kComplete, kAverage, kWard };
Linkage ParseLinkage(const std::string& name);  // single, complete, average, ward

// Agglomerative clustering of the rows of x (Euclidean), merging the closest pair of clusters
// while their linkage distance is < eps (scikit-learn's distance_threshold rule; ward distances
// as scipy's Lance-Williams update). Returns the cluster sizes.
std::vector<int> AgglomerativeClusterSizes(const MatrixD& x, double eps, Linkage linkage);
// Shannon entropy (natural log) of the cluster-size distribution p_k = n_k / N.
double ClusterEntropy(const MatrixD& x, double eps, Linkage linkage);

// log det(Cov(x) + eps I) over the D columns; Cov unbiased (1 / (N - 1)). For D > N the N x N
// Gram matrix gives the non-zero spectrum and the remaining D - N eigenvalues contribute log eps.
double EigenScore(const MatrixD& x, double eps);

// Biased MMD^2 estimate with k(a, b) = exp(-gamma ||a - b||^2):
// mean k(X, X) + mean k(Y, Y) - 2 mean k(X, Y) (diagonal terms included).
double MmdRbf(const MatrixD& x, const MatrixD& y, double gamma);
// Median heuristic: gamma = 1 / (2 median ||a - b||^2) over distinct pairs of the pooled rows of
// x and y; 1.0 when that median is 0.
double MedianHeuristicGamma(const MatrixD& x, const MatrixD& y);

// Shannon entropy (natural log) of the histogram of the rows of x on the grid with lower corner
// `lo` and cell widths `cell` (cell index floor((x - lo) / cell) per dimension).
double HistogramEntropy(const MatrixD& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& cell);

// Samples of inference m as an [N, H * A] matrix (row n = chunk n, step-major), or the chunk
// steps [h0, h1) only ([N, (h1 - h0) * A]).
MatrixD InferenceSamples(const SampleView& v, int m);
MatrixD InferenceSamples(const SampleView& v, int m, int h0, int h1);

// ---- the scorers -----------------------------------------------------------------------------

// Fit checks that every training episode has samples of one (H, A) shape and records the
// window; methods may look at the training samples (ACE: the per-dimension range).
class SamplingScorer : public detector::FailureScorer {
 public:
  void Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) override;
  std::vector<float> Score(const core::Episode& episode) const override;
  // u_m for every inference of a checked episode
  virtual std::vector<double> PerInference(const SampleView& v) const = 0;
  bool fitted() const { return A_ > 0; }

 protected:
  virtual void FitSamples(const std::vector<SampleView>&) {}
  int window_ = 1, H_ = 0, A_ = 0;
};

struct ClusterEntropyConfig {
  double eps = 0.05;              // distance threshold in action units
  std::string linkage = "ward";   // scikit-learn AgglomerativeClustering's default
  template <class V>
  void Visit(V&& v) {
    v("eps", eps);
    v("linkage", linkage);
  }
  void Validate(const std::string& m) const {
    Require(eps > 0, m, "eps must be > 0");
    try {
      ParseLinkage(linkage);
    } catch (const Error& e) {
      throw Error(m + ": " + e.what());
    }
  }
};

// Prefix of the recorded cluster-entropy columns of real OpenVLA rollouts (one per eps).
inline constexpr char kRecordedClusterEntropyPrefix[] = "action/entropy_linkage";
// The column a recorder writes for the cluster entropy at distance threshold eps when it keeps
// only per-step statistics of its samples: OpenVLA's LIBERO recorder (10 samples per step)
// writes "action/entropy_linkage.01" and "action/entropy_linkage.05".
std::string RecordedClusterEntropyColumn(double eps);

// Episodes without raw samples are scored from that recorded column when it exists for the
// config's eps (per step, then the window mean, as with samples); its clustering is the
// recorder's own (scikit-learn's agglomerative clustering, whose default linkage is ward, our
// default too). Training and scored episodes must then all carry the column.
class ClusterEntropyScorer : public SamplingScorer {
 public:
  explicit ClusterEntropyScorer(ClusterEntropyConfig c = {}) : config_(c), linkage_(ParseLinkage(c.linkage)) {}
  std::string Name() const override { return "cluster-entropy"; }
  void Fit(const std::vector<const core::Episode*>& train, const detector::FitOptions& options) override;
  std::vector<float> Score(const core::Episode& episode) const override;
  std::vector<double> PerInference(const SampleView& v) const override;

 private:
  // the recorded column's index in e's sample statistics; throws naming the episode without it
  int RecordedColumnIndex(const core::Episode& e) const;
  // the recorded per-step values of an episode without samples; throws naming the episode
  std::vector<double> RecordedPerStep(const core::Episode& e) const;
  ClusterEntropyConfig config_;
  Linkage linkage_;
  bool from_recorded_ = false;
};

struct EigenScoreConfig {
  double eps = 1e-3;  // ridge on the sample covariance
  template <class V>
  void Visit(V&& v) { v("eps", eps); }
  void Validate(const std::string& m) const { Require(eps > 0, m, "eps must be > 0"); }
};

class EigenScoreScorer : public SamplingScorer {
 public:
  explicit EigenScoreScorer(EigenScoreConfig c = {}) : config_(c) {}
  std::string Name() const override { return "eigenscore"; }
  std::vector<double> PerInference(const SampleView& v) const override;

 private:
  EigenScoreConfig config_;
};

// STAC: MMD^2 between the overlapping parts of consecutive chunks. Inference m at step s_m
// and m - 1 at s_{m-1}, delta = s_m - s_{m-1}: when H > 1 and 0 < delta < H, chunk steps
// [delta, H) of m - 1 against [0, H - delta) of m; otherwise (single-step policies, H = 1, or no
// overlap) the adjacent-sample variant, all of m - 1 against all of m. The first inference
// scores 0. gamma = bandwidth_scale / (2 median squared distance) per pair of sets.
struct StacConfig {
  double bandwidth_scale = 1.0;
  template <class V>
  void Visit(V&& v) { v("bandwidth_scale", bandwidth_scale); }
  void Validate(const std::string& m) const { Require(bandwidth_scale > 0, m, "bandwidth_scale must be > 0"); }
};

class StacScorer : public SamplingScorer {
 public:
  explicit StacScorer(StacConfig c = {}) : config_(c) {}
  std::string Name() const override { return "stac"; }
  std::vector<double> PerInference(const SampleView& v) const override;

 private:
  StacConfig config_;
};

// ACE: per chunk step h, the entropy of the histogram of the N sampled actions (the first
// `dims` action dimensions, 0 = all) on a grid whose cells are `cell` x the per-dimension range
// of the training samples (a zero range gets cell width 1), summed over the H chunk steps.
struct AceConfig {
  double cell = 0.03;
  int dims = 0;
  template <class V>
  void Visit(V&& v) {
    v("cell", cell);
    v("dims", dims);
  }
  void Validate(const std::string& m) const {
    Require(cell > 0, m, "cell must be > 0");
    Require(dims >= 0, m, "dims must be >= 0");
  }
};

class AceScorer : public SamplingScorer {
 public:
  explicit AceScorer(AceConfig c = {}) : config_(c) {}
  std::string Name() const override { return "ace"; }
  std::vector<double> PerInference(const SampleView& v) const override;
  const Eigen::VectorXd& lo() const { return lo_; }
  const Eigen::VectorXd& cell() const { return cell_; }

 protected:
  void FitSamples(const std::vector<SampleView>& train) override;

 private:
  AceConfig config_;
  Eigen::VectorXd lo_, cell_;
};

}  // namespace fdb::baselines
