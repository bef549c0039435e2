#include "detector/synthetic.h"

#include <cmath>

#include "core/random.h"

namespace fdb::detector {

std::vector<core::Episode> MakeSyntheticEpisodes(const SyntheticOptions& o) {
  core::Rng dirs(o.seed, "synthetic-directions");
  Eigen::VectorXf fail(o.dim), bump(o.dim);
  for (int j = 0; j < o.dim; ++j) fail[j] = float(dirs.Normal()), bump[j] = float(dirs.Normal());
  fail.normalize();
  const float ov = float(o.bump_overlap);
  bump = (ov * fail + std::sqrt(1 - ov * ov) * (bump - bump.dot(fail) * fail).normalized()).normalized();
  std::vector<core::Episode> out;
  for (int i = 0; i < o.episodes; ++i) {
    core::Rng rng(o.seed, "synthetic-episode", uint64_t(i));
    core::Episode e;
    e.id = i;
    e.seed = o.seed;
    e.success = !rng.Bernoulli(o.failure_rate);
    const int T = rng.UniformInt(o.min_steps, o.max_steps);
    e.length = T;
    e.embeddings.resize(T, o.dim);
    e.actions = core::MatrixF::Zero(T, 1);
    Eigen::VectorXf walk = Eigen::VectorXf::Zero(o.dim);
    int onset = -1, bump_at = -1;
    if (!e.success) {
      onset = rng.UniformInt(int(0.3 * T), int(0.7 * T));
      e.onset_step = onset;
      e.failure_type = core::FailureType::kOther;
    } else if (rng.Bernoulli(o.bump_rate)) {
      bump_at = rng.UniformInt(int(0.2 * T), int(0.8 * T));
    }
    for (int t = 0; t < T; ++t) {
      for (int j = 0; j < o.dim; ++j) walk[j] = 0.95f * walk[j] + float(0.1 * rng.Normal());
      Eigen::VectorXf x = walk;
      for (int j = 0; j < o.dim; ++j) x[j] += float(o.noise * rng.Normal());
      if (onset >= 0 && t >= onset) x += float(o.signal * std::min(1.0, (t - onset + 1) / 4.0)) * fail;
      if (bump_at >= 0 && std::abs(t - bump_at) < 4) x += float(o.bump_size) * bump;
      e.embeddings.row(t) = x.transpose();
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace fdb::detector
