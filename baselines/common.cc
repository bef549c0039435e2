#include "baselines/common.h"

#include <algorithm>
#include <cmath>

namespace fdb::baselines {

std::vector<nlohmann::json> Grid(
    const std::vector<std::pair<std::string, std::vector<nlohmann::json>>>& axes) {
  std::vector<nlohmann::json> out{nlohmann::json::object()};
  for (const auto& [key, values] : axes) {
    std::vector<nlohmann::json> next;
    for (const auto& base : out)
      for (const auto& v : values) {
        nlohmann::json j = base;
        j[key] = v;
        next.push_back(std::move(j));
      }
    out = std::move(next);
  }
  return out;
}

void CheckTrainSet(const std::vector<const core::Episode*>& train, const std::string& method,
                   bool need_both_classes) {
  Require(!train.empty(), method, "empty training set");
  int succ = 0, fail = 0;
  for (const auto* e : train) {
    Require(e != nullptr, method, "null episode in the training set");
    (e->success ? succ : fail) += 1;
  }
  if (need_both_classes) {
    Require(succ > 0, method, "the training set has no successful episodes (both classes are needed)");
    Require(fail > 0, method, "the training set has no failed episodes (both classes are needed)");
  }
}

namespace {
int StepsOf(const core::Episode& e) {
  return e.embeddings.rows() > 0 ? int(e.embeddings.rows()) : e.length;
}
}  // namespace

core::MatrixF PoolEpisode(const core::Episode& e, int window, int dim, const std::string& method) {
  const std::string where = "episode " + std::to_string(e.id);
  Require(e.embeddings.rows() > 0 && e.embeddings.cols() > 0, method, where + " has no embeddings");
  if (dim > 0)
    Require(e.embeddings.cols() == dim, method,
            where + " has embedding dim " + std::to_string(e.embeddings.cols()) +
                ", the fitted model expects " + std::to_string(dim));
  try {
    return detector::PoolWindows(e.embeddings, window);
  } catch (const Error& err) {
    throw Error(method + ": " + where + ": " + err.what());
  }
}

PooledSets PoolTrainSets(const std::vector<const core::Episode*>& train, int window,
                         const std::string& method) {
  CheckTrainSet(train, method, true);
  PooledSets s;
  s.dim = int(train.front()->embeddings.cols());
  std::vector<core::MatrixF> succ, fail;
  int64_t ns = 0, nf = 0;
  for (const auto* e : train) {
    core::MatrixF w = PoolEpisode(*e, window, s.dim, method);
    (e->success ? ns : nf) += w.rows();
    (e->success ? succ : fail).push_back(std::move(w));
  }
  auto stack = [&](const std::vector<core::MatrixF>& parts, int64_t n) {
    core::MatrixF m(n, s.dim);
    int64_t r = 0;
    for (const auto& p : parts) {
      m.middleRows(r, p.rows()) = p;
      r += p.rows();
    }
    return m;
  };
  s.success = stack(succ, ns);
  s.failure = stack(fail, nf);
  return s;
}

std::vector<float> PoolSteps(const std::vector<double>& per_step, int window) {
  FDB_CHECK(window >= 1 && !per_step.empty());
  const int T = int(per_step.size());
  std::vector<float> out(size_t(detector::NumWindows(T, window)));
  for (size_t k = 0; k < out.size(); ++k) {
    const int begin = int(k) * window, end = std::min(T, begin + window);
    double sum = 0;
    for (int t = begin; t < end; ++t) sum += per_step[size_t(t)];
    out[k] = float(sum / (end - begin));
  }
  return out;
}

std::vector<double> HoldInferences(const std::vector<double>& per_inference,
                                   const std::vector<int32_t>& inference_steps, int T, double before) {
  FDB_CHECK(per_inference.size() == inference_steps.size());
  std::vector<double> out(size_t(T), before);
  size_t m = 0;
  double current = before;
  for (int t = 0; t < T; ++t) {
    while (m < inference_steps.size() && inference_steps[m] <= t) current = per_inference[m++];
    out[size_t(t)] = current;
  }
  return out;
}

SampleView CheckSamples(const core::Episode& e, const std::string& method) {
  const std::string where = "episode " + std::to_string(e.id);
  Require(e.samples.has_value(), method, where + " has no action samples");
  const auto& s = *e.samples;
  Require(s.shape.size() == 4, method,
          where + ": samples must have rank 4 [M, N, H, A], got rank " + std::to_string(s.shape.size()));
  SampleView v;
  v.M = int(s.shape[0]);
  v.N = int(s.shape[1]);
  v.H = int(s.shape[2]);
  v.A = int(s.shape[3]);
  Require(v.M > 0 && v.N > 0 && v.H > 0 && v.A > 0, method, where + ": samples have an empty dimension");
  Require(int64_t(s.data.size()) == s.size(), method, where + ": samples data size does not match the shape");
  Require(int(e.inference_steps.size()) == v.M, method,
          where + ": inference_steps has " + std::to_string(e.inference_steps.size()) +
              " entries for " + std::to_string(v.M) + " inferences");
  const int T = StepsOf(e);
  for (int m = 0; m < v.M; ++m) {
    const int32_t st = e.inference_steps[size_t(m)];
    Require(st >= 0 && (T <= 0 || st < T), method,
            where + ": inference_steps[" + std::to_string(m) + "] = " + std::to_string(st) +
                " is outside [0, " + std::to_string(T) + ")");
    Require(m == 0 || st >= e.inference_steps[size_t(m - 1)], method,
            where + ": inference_steps must be non-decreasing (index " + std::to_string(m) + ")");
  }
  for (size_t i = 0; i < s.data.size(); ++i)
    Require(std::isfinite(s.data[i]), method, where + ": non-finite action sample at flat index " + std::to_string(i));
  v.data = s.data.data();
  v.steps = e.inference_steps.data();
  return v;
}

int EpisodeWindows(const core::Episode& e, int window, const std::string& method) {
  const int T = StepsOf(e);
  Require(T > 0, method, "episode " + std::to_string(e.id) + " has no steps");
  return detector::NumWindows(T, window);
}

}  // namespace fdb::baselines
