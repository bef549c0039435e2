#include "bench/latent.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "bench/plot.h"
#include "core/error.h"

namespace fdb::bench {

LatentProjection ProjectLatents(const std::vector<const core::Episode*>& episodes, int max_points) {
  if (episodes.empty()) throw Error("latent projection: no episodes");
  if (max_points < 2) throw Error("latent projection: max_points must be at least 2");
  const int64_t d = episodes.front()->embeddings.cols();
  if (d < 2) throw Error("latent projection: embeddings of width " + std::to_string(d) + ", need at least 2");
  int64_t steps = 0;
  for (const core::Episode* e : episodes) {
    if (e->embeddings.cols() != d)
      throw Error("latent projection: episode " + std::to_string(e->id) + " has embeddings of width " +
                  std::to_string(e->embeddings.cols()) + ", the first has " + std::to_string(d));
    if (!e->embeddings.allFinite())
      throw Error("latent projection: episode " + std::to_string(e->id) + " has non-finite embeddings");
    steps += e->embeddings.rows();
  }
  if (steps < 2) throw Error("latent projection: fewer than 2 steps");
  const int64_t stride = std::max<int64_t>(1, (steps + max_points - 1) / max_points);
  std::vector<LatentPoint> points;
  std::vector<std::pair<const core::Episode*, int64_t>> refs;
  for (const core::Episode* e : episodes)
    for (int64_t t = 0; t < e->embeddings.rows(); t += stride) refs.push_back({e, t});
  const int64_t n = static_cast<int64_t>(refs.size());
  Eigen::MatrixXd x(n, d);
  for (int64_t i = 0; i < n; ++i) x.row(i) = refs[i].first->embeddings.row(refs[i].second).cast<double>();
  const Eigen::RowVectorXd mean = x.colwise().mean();
  x.rowwise() -= mean;
  const Eigen::MatrixXd cov = (x.transpose() * x) / double(std::max<int64_t>(1, n - 1));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  if (eig.info() != Eigen::Success) throw Error("latent projection: the eigen-decomposition failed");
  // eigenvalues ascending: the last two are the leading components
  Eigen::MatrixXd axes(d, 2);
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd v = eig.eigenvectors().col(d - 1 - k);
    Eigen::Index arg = 0;
    v.cwiseAbs().maxCoeff(&arg);
    if (v[arg] < 0) v = -v;
    axes.col(k) = v;
  }
  const double total = std::max(1e-300, eig.eigenvalues().sum());
  LatentProjection p;
  for (int k = 0; k < 2; ++k) p.explained[k] = std::max(0.0, eig.eigenvalues()[d - 1 - k]) / total;
  const Eigen::MatrixXd y = x * axes;
  p.points.resize(size_t(n));
  for (int64_t i = 0; i < n; ++i) {
    const core::Episode& e = *refs[i].first;
    LatentPoint& q = p.points[size_t(i)];
    q.x = y(i, 0);
    q.y = y(i, 1);
    q.success_episode = e.success;
    q.after_onset = !e.success && (!e.onset_step || refs[i].second >= *e.onset_step);
  }
  return p;
}

void WriteLatentFigure(const LatentProjection& p, const std::string& title, const std::string& png) {
  Figure f;
  f.title = title;
  f.columns = 2;
  f.width = 1200;
  f.height = 520;
  auto axis = [&](int k) {
    char b[64];
    std::snprintf(b, sizeof(b), "PC %d (%.0f%% of the variance)", k + 1, 100 * p.explained[k]);
    return std::string(b);
  };
  for (int panel = 0; panel < 2; ++panel) {
    LinePlot lp;
    lp.title = panel == 0 ? "uniform trajectory-level labels" : "onset-aware labels (simulator onset)";
    lp.xlabel = axis(0);
    lp.ylabel = axis(1);
    Series ok, pre, bad;
    ok.label = "success episode";
    ok.color = "#1f77b4";
    pre.label = "failure episode, before onset";
    pre.color = "#9ecae1";
    bad.label = panel == 0 ? "failure episode" : "failure episode, from onset";
    bad.color = "#d62728";
    for (Series* s : {&ok, &pre, &bad}) s->style = "points";
    for (const LatentPoint& q : p.points) {
      Series& s = q.success_episode ? ok : (panel == 0 || q.after_onset ? bad : pre);
      s.x.push_back(q.x);
      s.y.push_back(q.y);
    }
    for (Series* s : {&ok, &pre, &bad})
      if (!s->x.empty()) lp.series.push_back(*s);
    f.panels.push_back(lp);
  }
  WriteFigure(f, png);
}

}  // namespace fdb::bench
