// Per-step scoring latency of every registered baseline (docs/baselines.md, "Latency").
//
// Each benchmark fits its method once (cached; fitting is not timed) and then times Score on
// one T = 130-step episode at window 1, so time / 130 is the per-step cost of the detector
// itself. Embedding methods run at d = 256 and d = 4096; k-NN and PCA-KMeans compare against
// 27,040 training windows (the paper's ~27k), Mahalanobis and the learned methods train on
// fewer rows (their scoring cost does not depend on the training-set size). Multi-sampling
// methods run on N = 10 samples of A = 7 actions, single-step (H = 1, one inference per step,
// OpenVLA-style) and chunked (H = 50, one inference every 5 steps, pi0-style).
//
// Times are wall-clock (UseRealTime: Eigen's GEMMs run on OpenMP threads). Counters:
// us_per_step (detector wall time per environment step, in microseconds; the library prints
// inverted rates with an "s" suffix, read it as us); for multi-sampling methods also
// policy_calls_per_step (N = 10 policy samples per inference, divided by the replanning
// interval) and implied_policy_ms_per_step = policy_calls_per_step x policy_call_ms, the
// sampling cost the method imposes on the policy. policy_call_ms is a model parameter, not a
// measurement: the environment variable FDB_POLICY_CALL_MS (default 100 ms, a 7B VLA forward
// pass on one GPU); embedding and token methods need no extra policy calls (counter 0).
//
// BM_KnnSplit/<data>/<index> scores a whole evaluation split with k-NN (default k = 5): 150
// query episodes of 130 windows (19,500 windows, window 1) against 27,040 training windows of
// d = 4096, one Score call per episode, timed together (one iteration; fitting not timed).
// <index> is the config's "index" (exact, pca-rerank; exact on the gaussian data only, its cost
// does not depend on the data). <data> is "gaussian" (the episodes
// above: i.i.d. N(0, 1) with a shift on 4 dimensions, where cosine neighbours are nearly
// ties) or "clustered" (stand-in-like: 10 tasks' smooth trajectories in a 64-dimensional
// latent space mapped into R^4096, failures drifting off after their onset, plus isotropic
// noise). Counters for the index: recall_at_k of its neighbours and max_abs_err of its scores
// against exact search, both measured (untimed) on the first 10 query episodes and both sets.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "baselines/embedding_distance.h"
#include "baselines/registry.h"
#include "core/random.h"

namespace fdb::baselines {
namespace {

constexpr int kSteps = 130;
constexpr int kSamples = 10;  // N policy samples per inference
constexpr int kActions = 7;

double PolicyCallMs() {
  const char* v = std::getenv("FDB_POLICY_CALL_MS");
  return v ? std::atof(v) : 100.0;
}

struct Variant {
  int d = 256;       // embedding dim
  int H = 1;         // chunk length
  int stride = 1;    // steps between inferences
  int train_rows = 27040;
};

core::Episode MakeEpisode(int id, bool success, int T, const Variant& v, bool extras) {
  core::Rng rng(7, "bench-episode", uint64_t(id));
  core::Episode e;
  e.id = id;
  e.success = success;
  e.length = T;
  e.embeddings.resize(T, v.d);
  const float shift = success ? 0.f : 0.5f;
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < v.d; ++j) e.embeddings(t, j) = float(rng.Normal()) + (j < 4 ? shift : 0.f);
  e.actions = core::MatrixF::Zero(T, kActions);
  if (!extras) return e;
  const int M = (T + v.stride - 1) / v.stride;
  core::TensorF s;
  s.shape = {M, kSamples, v.H, kActions};
  s.data.resize(size_t(s.size()));
  for (auto& x : s.data) x = float(0.1 * rng.Normal());
  e.samples = std::move(s);
  for (int m = 0; m < M; ++m) e.inference_steps.push_back(m * v.stride);
  core::MatrixF p(T, 7), h(T, 7);
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 7; ++k) p(t, k) = float(0.2 + 0.8 * rng.Uniform()), h(t, k) = float(rng.Uniform());
  e.token_prob = p;
  e.token_entropy = h;
  return e;
}

nlohmann::json BenchConfig(const Method& m) {
  // scoring cost is set by the architecture; keep the paper's widths, train briefly
  if (m.name == "rnd" || m.name == "logpzo") return {{"epochs", 1}};
  if (m.name == "safe-mlp" || m.name == "safe-lstm") return {{"epochs", 1}};
  return nlohmann::json::object();
}

struct Fitted {
  std::unique_ptr<detector::FailureScorer> scorer;
  core::Episode query;
};

const Fitted& Get(const Method& m, const Variant& v) {
  static std::map<std::string, std::unique_ptr<Fitted>> cache;
  const std::string key = m.name + "/" + std::to_string(v.d) + "/" + std::to_string(v.H) + "/" +
                          std::to_string(v.train_rows);
  auto& slot = cache[key];
  if (!slot) {
    slot = std::make_unique<Fitted>();
    const bool extras = m.input != Input::kEmbeddings;
    std::vector<core::Episode> train;
    const int episodes = std::max(2, v.train_rows / kSteps);
    for (int i = 0; i < episodes; ++i) train.push_back(MakeEpisode(i, i % 2 == 0, kSteps, v, extras));
    std::vector<const core::Episode*> ptrs;
    for (const auto& e : train) ptrs.push_back(&e);
    slot->scorer = m.make(BenchConfig(m));
    detector::FitOptions o;
    o.window = 1;
    o.threads = 2;
    slot->scorer->Fit(ptrs, o);
    slot->query = MakeEpisode(100000, false, kSteps, v, extras);
  }
  return *slot;
}

void BM_Score(benchmark::State& state, const Method* m, Variant v) {
  const Fitted& f = Get(*m, v);
  for (auto _ : state) benchmark::DoNotOptimize(f.scorer->Score(f.query));
  state.SetItemsProcessed(int64_t(state.iterations()) * kSteps);
  state.counters["us_per_step"] =
      benchmark::Counter(double(kSteps) * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                   benchmark::Counter::kInvert);
  const double calls = m->multi_sampling ? double(kSamples) / v.stride : 0.0;
  state.counters["policy_calls_per_step"] = calls;
  state.counters["implied_policy_ms_per_step"] = calls * PolicyCallMs();
}

// ---- k-NN on a whole split ------------------------------------------------------------------

constexpr int kSplitDim = 4096, kSplitTrain = 208, kSplitQueries = 150, kLatent = 64, kTasks = 10;

// stand-in-like episode: task id % 10, a smooth path through the task's region of the latent
// space, an episode offset, after step 65 a failure drifts in its own direction; mapped by a
// fixed random [64, d] matrix, plus noise
core::Episode ClusteredEpisode(int id, bool success, const core::MatrixF& map,
                               const core::MatrixF& tasks) {
  core::Rng rng(11, "bench-clustered", uint64_t(id));
  const int task = id % kTasks;
  Eigen::RowVectorXf offset(kLatent), drift(kLatent), phase(kLatent);
  for (int j = 0; j < kLatent; ++j)
    offset[j] = float(0.2 * rng.Normal()), drift[j] = float(0.02 * rng.Normal()),
    phase[j] = float(6.283 * rng.Uniform());
  core::MatrixF z(kSteps, kLatent);
  for (int t = 0; t < kSteps; ++t)
    for (int j = 0; j < kLatent; ++j)
      z(t, j) = tasks(task, j) + offset[j] + 0.5f * std::sin(0.05f * float(t) + phase[j]) +
                (!success && t > 65 ? drift[j] * float(t - 65) : 0.f) + float(0.05 * rng.Normal());
  core::Episode e;
  e.id = id;
  e.success = success;
  e.length = kSteps;
  e.embeddings = z * map;
  for (int t = 0; t < kSteps; ++t)
    for (int j = 0; j < kSplitDim; ++j) e.embeddings(t, j) += float(0.05 * rng.Normal());
  e.actions = core::MatrixF::Zero(kSteps, kActions);
  return e;
}

struct Split {
  std::vector<core::Episode> train, queries;
};

const Split& GetSplit(const std::string& data) {
  static std::map<std::string, std::unique_ptr<Split>> cache;
  auto& slot = cache[data];
  if (!slot) {
    slot = std::make_unique<Split>();
    core::Rng rng(12, "bench-clustered-map");
    core::MatrixF map(kLatent, kSplitDim), tasks(kTasks, kLatent);
    for (int i = 0; i < map.size(); ++i)
      map.data()[i] = float(rng.Normal() / std::sqrt(double(kLatent)));
    for (int i = 0; i < tasks.size(); ++i) tasks.data()[i] = float(rng.Normal());
    Variant v;
    v.d = kSplitDim;
    auto make = [&](int id, bool success) {
      return data == "gaussian" ? MakeEpisode(id, success, kSteps, v, false)
                                : ClusteredEpisode(id, success, map, tasks);
    };
    for (int i = 0; i < kSplitTrain; ++i) slot->train.push_back(make(i, i % 2 == 0));
    for (int i = 0; i < kSplitQueries; ++i) slot->queries.push_back(make(100000 + i, i % 3 != 0));
  }
  return *slot;
}

void BM_KnnSplit(benchmark::State& state, std::string data, std::string index) {
  const Split& split = GetSplit(data);
  std::vector<const core::Episode*> ptrs;
  for (const auto& e : split.train) ptrs.push_back(&e);
  CosineKnn knn(ConfigFromJson<KnnConfig>({{"index", index}}, "knn"));
  detector::FitOptions o;
  o.window = 1;
  o.threads = 2;
  knn.Fit(ptrs, o);
  for (auto _ : state)
    for (const auto& e : split.queries) benchmark::DoNotOptimize(knn.Score(e));
  state.counters["windows"] = double(kSplitQueries * kSteps);
  state.counters["train_windows"] = double(knn.refs(0).rows() + knn.refs(1).rows());
  if (!knn.approximate()) return;
  double recall = 0, err = 0;
  for (int i = 0; i < 10; ++i) {
    const core::MatrixF& w = split.queries[size_t(i)].embeddings;  // window 1: pooled = steps
    Eigen::VectorXf exact_score = Eigen::VectorXf::Zero(w.rows()), score = exact_score;
    for (int s = 0; s < 2; ++s) {
      const Neighbours exact = ExactCosineNeighbours(NormalizeRows(w), knn.refs(s), knn.config().k);
      const Neighbours approx = knn.Search(s, w);
      recall += NeighbourRecall(approx, exact) / 20;
      const float sign = s == 0 ? 1.f : -1.f;
      exact_score += sign * MeanCosineDistance(exact);
      score += sign * MeanCosineDistance(approx);
    }
    err = std::max(err, double((score - exact_score).cwiseAbs().maxCoeff()));
  }
  state.counters["recall_at_k"] = recall;
  state.counters["max_abs_err"] = err;
}

void RegisterAll() {
  // exact search costs the same on either data (about 4.3 TFLOP), so it runs on one
  for (const auto& [data, index] : std::vector<std::pair<std::string, std::string>>{
           {"gaussian", "exact"}, {"gaussian", "pca-rerank"}, {"clustered", "pca-rerank"}})
    benchmark::RegisterBenchmark(("BM_KnnSplit/" + data + "/" + index).c_str(), BM_KnnSplit, data,
                                 index)
        ->Unit(benchmark::kSecond)
        ->UseRealTime()
        ->Iterations(1);
  for (const auto& m : Methods()) {
    std::vector<std::pair<std::string, Variant>> variants;
    if (m.input == Input::kEmbeddings) {
      for (int d : {256, 4096}) {
        Variant v;
        v.d = d;
        if (m.name != "knn" && m.name != "pca-kmeans") v.train_rows = m.family == "classifier" || m.name == "rnd" || m.name == "logpzo" ? 1040 : 8320;
        if (m.name == "pca-kmeans" && d == 4096) v.train_rows = 8320;
        std::string label = "d";  // (not "d" + to_string: GCC 12 -Wrestrict false positive)
        label += std::to_string(d);
        variants.push_back({label, v});
      }
    } else if (m.input == Input::kSamples) {
      Variant single, chunk;
      single.d = chunk.d = 8;
      single.train_rows = chunk.train_rows = 4 * kSteps;
      chunk.H = 50;
      chunk.stride = 5;
      variants.push_back({"single-step", single});
      variants.push_back({"chunk50-every5", chunk});
    } else {
      Variant v;
      v.d = 8;
      v.train_rows = 4 * kSteps;
      variants.push_back({"K7", v});
    }
    for (const auto& [label, v] : variants)
      benchmark::RegisterBenchmark(("BM_Score/" + m.name + "/" + label).c_str(), BM_Score, &m, v)
          ->Unit(benchmark::kMillisecond)->UseRealTime();
  }
}

}  // namespace
}  // namespace fdb::baselines

int main(int argc, char** argv) {
  fdb::baselines::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
