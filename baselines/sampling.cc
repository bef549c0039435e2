// GCC 12's AVX-512 intrinsics headers give false -Wuninitialized warnings (their
// _mm512_undefined_* placeholders) once Eigen's vectorised exp is inlined here; only that
// warning is off, and only for GCC 12.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include "baselines/sampling.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace fdb::baselines {

Linkage ParseLinkage(const std::string& name) {
  if (name == "single") return Linkage::kSingle;
  if (name == "complete") return Linkage::kComplete;
  if (name == "average") return Linkage::kAverage;
  if (name == "ward") return Linkage::kWard;
  throw Error("unknown linkage '" + name + "' (expected single, complete, average or ward)");
}

std::vector<int> AgglomerativeClusterSizes(const MatrixD& x, double eps, Linkage linkage) {
  const int n = int(x.rows());
  FDB_CHECK(n > 0);
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d(i, j) = (x.row(i) - x.row(j)).norm();
  std::vector<int> size(size_t(n), 1);
  std::vector<bool> alive(size_t(n), true);
  for (int merges = 0; merges < n - 1; ++merges) {
    // the closest pair of live clusters
    int bi = -1, bj = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (!alive[size_t(i)]) continue;
      for (int j = i + 1; j < n; ++j)
        if (alive[size_t(j)] && d(i, j) < best) best = d(i, j), bi = i, bj = j;
    }
    if (bi < 0 || !(best < eps)) break;
    // Lance-Williams update: cluster bi becomes bi u bj
    const double ni = size[size_t(bi)], nj = size[size_t(bj)];
    for (int k = 0; k < n; ++k) {
      if (!alive[size_t(k)] || k == bi || k == bj) continue;
      const double dik = d(bi, k), djk = d(bj, k), nk = size[size_t(k)];
      double v = 0;
      switch (linkage) {
        case Linkage::kSingle: v = std::min(dik, djk); break;
        case Linkage::kComplete: v = std::max(dik, djk); break;
        case Linkage::kAverage: v = (ni * dik + nj * djk) / (ni + nj); break;
        case Linkage::kWard:
          v = std::sqrt(std::max(0.0, ((ni + nk) * dik * dik + (nj + nk) * djk * djk - nk * best * best) /
                                          (ni + nj + nk)));
          break;
      }
      d(bi, k) = d(k, bi) = v;
    }
    size[size_t(bi)] += size[size_t(bj)];
    alive[size_t(bj)] = false;
  }
  std::vector<int> out;
  for (int i = 0; i < n; ++i)
    if (alive[size_t(i)]) out.push_back(size[size_t(i)]);
  return out;
}

double ClusterEntropy(const MatrixD& x, double eps, Linkage linkage) {
  const std::vector<int> sizes = AgglomerativeClusterSizes(x, eps, linkage);
  const double n = double(x.rows());
  double h = 0;
  for (int s : sizes) {
    const double p = s / n;
    h -= p * std::log(p);
  }
  return h;
}

double EigenScore(const MatrixD& x, double eps) {
  const int64_t n = x.rows(), d = x.cols();
  FDB_CHECK(n > 0 && d > 0 && eps > 0);
  const MatrixD xc = x.rowwise() - x.colwise().mean();
  const double denom = n > 1 ? double(n - 1) : 1.0;
  Eigen::VectorXd ev;
  double rest = 0;
  if (d <= n) {
    ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(xc.transpose().lazyProduct(xc) / denom,
                                                         Eigen::EigenvaluesOnly).eigenvalues();
  } else {
    ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(xc.lazyProduct(xc.transpose()) / denom,
                                                         Eigen::EigenvaluesOnly).eigenvalues();
    rest = double(d - n) * std::log(eps);
  }
  double s = rest;
  for (int i = 0; i < ev.size(); ++i) s += std::log(std::max(ev[i], 0.0) + eps);
  return s;
}

namespace {
// N is small (10 samples): lazy products keep these off the threaded GEMM path, whose
// start-up cost dominates at this size
Eigen::MatrixXd SquaredDist(const MatrixD& a, const MatrixD& b) {
  Eigen::MatrixXd d = -2.0 * a.lazyProduct(b.transpose());
  d.colwise() += a.rowwise().squaredNorm();
  d.rowwise() += b.rowwise().squaredNorm().transpose();
  return d.cwiseMax(0.0);
}
}  // namespace

double MmdRbf(const MatrixD& x, const MatrixD& y, double gamma) {
  FDB_CHECK(x.rows() > 0 && y.rows() > 0 && x.cols() == y.cols());
  const double kxx = (-gamma * SquaredDist(x, x).array()).exp().mean();
  const double kyy = (-gamma * SquaredDist(y, y).array()).exp().mean();
  const double kxy = (-gamma * SquaredDist(x, y).array()).exp().mean();
  return std::max(0.0, kxx + kyy - 2.0 * kxy);
}

double MedianHeuristicGamma(const MatrixD& x, const MatrixD& y) {
  MatrixD z(x.rows() + y.rows(), x.cols());
  z << x, y;
  const Eigen::MatrixXd d = SquaredDist(z, z);
  std::vector<double> v;
  for (int64_t i = 0; i < z.rows(); ++i)
    for (int64_t j = i + 1; j < z.rows(); ++j) v.push_back(d(i, j));
  if (v.empty()) return 1.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double med = v[mid];
  if (v.size() % 2 == 0) {  // mean of the two middle values, as numpy's median
    const double lower = *std::max_element(v.begin(), v.begin() + mid);
    med = 0.5 * (med + lower);
  }
  return med > 0 ? 1.0 / (2.0 * med) : 1.0;
}

double HistogramEntropy(const MatrixD& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& cell) {
  FDB_CHECK(x.rows() > 0 && x.cols() == lo.size() && x.cols() == cell.size());
  const int64_t n = x.rows(), d = x.cols();
  std::vector<std::vector<int64_t>> keys(static_cast<size_t>(n), std::vector<int64_t>(static_cast<size_t>(d)));
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) keys[size_t(i)][size_t(j)] = int64_t(std::floor((x(i, j) - lo[j]) / cell[j]));
  std::sort(keys.begin(), keys.end());
  double h = 0;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    const double p = double(j - i) / double(n);
    h -= p * std::log(p);
    i = j;
  }
  return h;
}

MatrixD InferenceSamples(const SampleView& v, int m, int h0, int h1) {
  FDB_CHECK(0 <= h0 && h0 < h1 && h1 <= v.H && 0 <= m && m < v.M);
  MatrixD out(v.N, int64_t(h1 - h0) * v.A);
  for (int n = 0; n < v.N; ++n) {
    const float* p = v.at(m, n) + int64_t(h0) * v.A;
    for (int64_t j = 0; j < out.cols(); ++j) out(n, j) = p[j];
  }
  return out;
}

MatrixD InferenceSamples(const SampleView& v, int m) { return InferenceSamples(v, m, 0, v.H); }

// ---- SamplingScorer --------------------------------------------------------------------------

void SamplingScorer::Fit(const std::vector<const core::Episode*>& train,
                         const detector::FitOptions& options) {
  Require(options.window >= 1, Name(), "window must be >= 1");
  CheckTrainSet(train, Name(), false);
  std::vector<SampleView> views;
  for (const auto* e : train) {
    views.push_back(CheckSamples(*e, Name()));
    Require(views.back().H == views.front().H && views.back().A == views.front().A, Name(),
            "episode " + std::to_string(e->id) + ": samples shape (H, A) differs from the first episode's");
  }
  window_ = options.window;
  H_ = views.front().H;
  A_ = views.front().A;
  FitSamples(views);
}

std::vector<float> SamplingScorer::Score(const core::Episode& e) const {
  Require(fitted(), Name(), "Score called before Fit");
  const int windows = EpisodeWindows(e, window_, Name());
  const SampleView v = CheckSamples(e, Name());
  Require(v.H == H_ && v.A == A_, Name(),
          "episode " + std::to_string(e.id) + ": samples have H = " + std::to_string(v.H) + ", A = " +
              std::to_string(v.A) + ", the fitted method expects H = " + std::to_string(H_) +
              ", A = " + std::to_string(A_));
  const int T = e.embeddings.rows() > 0 ? int(e.embeddings.rows()) : e.length;
  const std::vector<int32_t> steps(v.steps, v.steps + v.M);
  std::vector<float> out = PoolSteps(HoldInferences(PerInference(v), steps, T), window_);
  FDB_CHECK(int(out.size()) == windows);
  return out;
}

// ---- methods ---------------------------------------------------------------------------------

std::string RecordedClusterEntropyColumn(double eps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", eps);
  std::string s = buf;
  if (s.rfind("0.", 0) == 0) s.erase(0, 1);  // 0.05 -> .05, as the recorder names it
  return kRecordedClusterEntropyPrefix + s;
}

int ClusterEntropyScorer::RecordedColumnIndex(const core::Episode& e) const {
  const std::string col = RecordedClusterEntropyColumn(config_.eps);
  const int c = e.sample_stats ? e.sample_stats->Column(col) : -1;
  if (c < 0) {
    std::string have;
    if (e.sample_stats)
      for (const auto& n : e.sample_stats->names) have += (have.empty() ? "" : ", ") + n;
    throw Error(Name() + ": episode " + std::to_string(e.id) + " has neither action samples nor the recorded column " +
                col + " (eps " + std::to_string(config_.eps) + ")" +
                (have.empty() ? std::string() : "; recorded: " + have));
  }
  return c;
}

std::vector<double> ClusterEntropyScorer::RecordedPerStep(const core::Episode& e) const {
  const int c = RecordedColumnIndex(e);
  const core::MatrixF& v = e.sample_stats->values;  // row-major: one column is strided
  std::vector<double> out(size_t(v.rows()));
  for (int64_t t = 0; t < v.rows(); ++t) out[size_t(t)] = v(t, c);
  return out;
}

void ClusterEntropyScorer::Fit(const std::vector<const core::Episode*>& train,
                               const detector::FitOptions& options) {
  const bool any_samples = std::any_of(train.begin(), train.end(),
                                       [](const core::Episode* e) { return e && e->samples.has_value(); });
  from_recorded_ = !train.empty() && !any_samples;
  if (!from_recorded_) return SamplingScorer::Fit(train, options);
  Require(options.window >= 1, Name(), "window must be >= 1");
  CheckTrainSet(train, Name(), false);
  for (const auto* e : train) RecordedColumnIndex(*e);  // every training episode has the column
  window_ = options.window;
  A_ = 1;  // fitted (nothing is learned from the training set)
}

std::vector<float> ClusterEntropyScorer::Score(const core::Episode& e) const {
  if (!from_recorded_) return SamplingScorer::Score(e);
  const int windows = EpisodeWindows(e, window_, Name());
  std::vector<float> out = PoolSteps(RecordedPerStep(e), window_);
  Require(int(out.size()) == windows, Name(),
          "episode " + std::to_string(e.id) + ": the recorded column has " +
              std::to_string(e.sample_stats->values.rows()) + " steps, the episode " + std::to_string(e.length));
  return out;
}

std::vector<double> ClusterEntropyScorer::PerInference(const SampleView& v) const {
  std::vector<double> u(size_t(v.M));
  for (int m = 0; m < v.M; ++m) u[size_t(m)] = ClusterEntropy(InferenceSamples(v, m), config_.eps, linkage_);
  return u;
}

std::vector<double> EigenScoreScorer::PerInference(const SampleView& v) const {
  std::vector<double> u(size_t(v.M));
  for (int m = 0; m < v.M; ++m) u[size_t(m)] = EigenScore(InferenceSamples(v, m), config_.eps);
  return u;
}

std::vector<double> StacScorer::PerInference(const SampleView& v) const {
  std::vector<double> u(size_t(v.M), 0.0);
  for (int m = 1; m < v.M; ++m) {
    const int delta = v.steps[m] - v.steps[m - 1];
    MatrixD prev, cur;
    if (v.H > 1 && delta > 0 && delta < v.H) {
      prev = InferenceSamples(v, m - 1, delta, v.H);
      cur = InferenceSamples(v, m, 0, v.H - delta);
    } else {
      prev = InferenceSamples(v, m - 1);
      cur = InferenceSamples(v, m);
    }
    const double gamma = config_.bandwidth_scale * MedianHeuristicGamma(prev, cur);
    u[size_t(m)] = MmdRbf(prev, cur, gamma);
  }
  return u;
}

void AceScorer::FitSamples(const std::vector<SampleView>& train) {
  const int dims = config_.dims == 0 ? A_ : std::min(config_.dims, A_);
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(dims, std::numeric_limits<double>::infinity());
  Eigen::VectorXd hi = -lo;
  for (const auto& v : train)
    for (int m = 0; m < v.M; ++m)
      for (int n = 0; n < v.N; ++n)
        for (int h = 0; h < v.H; ++h) {
          const float* a = v.at(m, n) + int64_t(h) * v.A;
          for (int j = 0; j < dims; ++j) {
            lo[j] = std::min(lo[j], double(a[j]));
            hi[j] = std::max(hi[j], double(a[j]));
          }
        }
  lo_ = lo;
  cell_.resize(dims);
  for (int j = 0; j < dims; ++j) {
    const double range = hi[j] - lo[j];
    cell_[j] = range > 0 ? config_.cell * range : 1.0;
  }
}

std::vector<double> AceScorer::PerInference(const SampleView& v) const {
  const int dims = int(lo_.size());
  std::vector<double> u(size_t(v.M), 0.0);
  MatrixD pts(v.N, dims);
  for (int m = 0; m < v.M; ++m)
    for (int h = 0; h < v.H; ++h) {
      for (int n = 0; n < v.N; ++n) {
        const float* a = v.at(m, n) + int64_t(h) * v.A;
        for (int j = 0; j < dims; ++j) pts(n, j) = a[j];
      }
      u[size_t(m)] += HistogramEntropy(pts, lo_, cell_);
    }
  return u;
}

}  // namespace fdb::baselines
