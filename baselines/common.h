// Shared pieces of the baselines: configuration structs read and written through one visitor,
// search-space grids, input validation, and the mapping of per-step / per-inference quantities
// onto the Hide-and-Seek windows.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/episode.h"
#include "core/error.h"
#include "detector/scorer.h"

namespace fdb::baselines {

// Double-precision row-major matrix for statistics (means, covariances).
using MatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---- configuration ---------------------------------------------------------------------------
// A config struct lists its fields once, in `template <class V> void Visit(V&& v)` calling
// v("key", field); ToJson and FromJson are built on that visitor (STYLE.md 9).
template <class C>
nlohmann::json ConfigToJson(const C& config) {
  C c = config;
  nlohmann::json j = nlohmann::json::object();
  c.Visit([&](const char* key, auto& field) { j[key] = field; });
  return j;
}

// Unknown keys, wrong types and values rejected by C::Validate() raise fdb::Error naming the
// method and the key.
template <class C>
C ConfigFromJson(const nlohmann::json& j, const std::string& method) {
  C c;
  if (j.is_null()) {
    c.Validate(method);
    return c;
  }
  if (!j.is_object()) throw Error(method + ": config must be a JSON object, got " + j.dump());
  std::vector<std::string> known;
  c.Visit([&](const char* key, auto& field) {
    known.push_back(key);
    auto it = j.find(key);
    if (it == j.end()) return;
    try {
      field = it->template get<std::decay_t<decltype(field)>>();
    } catch (const nlohmann::json::exception&) {
      throw Error(method + ": config key '" + key + "' has the wrong type (" + it->dump() + ")");
    }
  });
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool found = false;
    for (const auto& k : known) found = found || k == it.key();
    if (!found) throw Error(method + ": unknown config key '" + it.key() + "'");
  }
  c.Validate(method);
  return c;
}

// Cartesian product of the listed values: {{"k", {1, 5}}, {"p", {32, 64}}} -> 4 configs.
std::vector<nlohmann::json> Grid(
    const std::vector<std::pair<std::string, std::vector<nlohmann::json>>>& axes);

// Throws fdb::Error "<method>: <what>" unless cond.
inline void Require(bool cond, const std::string& method, const std::string& what) {
  if (!cond) throw Error(method + ": " + what);
}

// ---- training data -------------------------------------------------------------------------
// Checks a training set: non-empty, no null pointers, and (when need_both_classes) at least one
// success and one failure. Throws fdb::Error naming the method.
void CheckTrainSet(const std::vector<const core::Episode*>& train, const std::string& method,
                   bool need_both_classes);

// Window-pooled embeddings of every training episode, split by label and stacked:
// success rows and failure rows (each [n, d], row-major float). All episodes must share d.
struct PooledSets {
  core::MatrixF success, failure;
  int dim = 0;
};
PooledSets PoolTrainSets(const std::vector<const core::Episode*>& train, int window,
                         const std::string& method);

// Pooled windows of one episode, checked against the fitted dimension.
core::MatrixF PoolEpisode(const core::Episode& e, int window, int dim, const std::string& method);

// ---- per-step quantities onto windows --------------------------------------------------------
// Window score = mean of the per-step values over the window's steps (the last window may be
// partial): ceil(T / w) values. Causal because each window only reads its own steps.
std::vector<float> PoolSteps(const std::vector<double>& per_step, int window);

// Per-step values from per-inference values: step t takes the value of the latest inference
// with inference_steps[m] <= t (steps before the first inference take `before`). So a window
// never sees an inference that happens after it.
std::vector<double> HoldInferences(const std::vector<double>& per_inference,
                                   const std::vector<int32_t>& inference_steps, int T,
                                   double before = 0.0);

// Validated view of an episode's action samples [M, N, H, A].
struct SampleView {
  int M = 0, N = 0, H = 0, A = 0;
  const float* data = nullptr;
  const int32_t* steps = nullptr;  // inference_steps [M]
  // pointer to sample n of inference m: H * A floats, chunk step-major
  const float* at(int m, int n) const { return data + (int64_t(m) * N + n) * H * A; }
};
// Throws fdb::Error naming the method and the episode when samples are absent, of the wrong
// rank, non-finite, or inconsistent with inference_steps (size M, non-decreasing, in [0, T)).
SampleView CheckSamples(const core::Episode& e, const std::string& method);

// Number of windows, after checking that the episode has steps.
int EpisodeWindows(const core::Episode& e, int window, const std::string& method);

}  // namespace fdb::baselines
