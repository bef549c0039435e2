#include "baselines/registry.h"

#include "baselines/embedding_distance.h"
#include "baselines/learned_ood.h"
#include "baselines/safe.h"
#include "baselines/sampling.h"
#include "baselines/token.h"

namespace fdb::baselines {

namespace {
using nlohmann::json;

// one registry entry for scorer S configured by C
template <class S, class C>
Method Entry(std::string name, std::string family, std::string summary, Input input,
             std::vector<json> space) {
  Method m;
  m.name = name;
  m.family = std::move(family);
  m.summary = std::move(summary);
  m.input = input;
  m.multi_sampling = input == Input::kSamples;
  m.defaults = ConfigToJson(C{});
  m.search_space = std::move(space);
  m.make = [name](const json& config) -> std::unique_ptr<detector::FailureScorer> {
    return std::make_unique<S>(ConfigFromJson<C>(config, name));
  };
  return m;
}

Method TokenEntry(std::string name, std::string summary, TokenStat stat, Input input) {
  Method m;
  m.name = name;
  m.family = "token";
  m.summary = std::move(summary);
  m.input = input;
  m.defaults = json::object();
  m.search_space = {json::object()};
  m.make = [name, stat](const json& config) -> std::unique_ptr<detector::FailureScorer> {
    ConfigFromJson<NoConfig>(config, name);
    return std::make_unique<TokenScorer>(stat);
  };
  return m;
}

std::vector<Method> Build() {
  std::vector<Method> v;
  v.push_back(Entry<Mahalanobis, MahalanobisConfig>(
      "mahalanobis", "ood", "Mahalanobis distance to the success Gaussian minus the failure one",
      Input::kEmbeddings, Grid({{"reg", {1e-4, 1e-2}}})));
  v.push_back(Entry<CosineKnn, KnnConfig>(
      "knn", "ood", "mean cosine distance to the k nearest success windows minus failure windows",
      Input::kEmbeddings, Grid({{"k", {1, 5, 10}}})));
  v.push_back(Entry<PcaKMeans, PcaKMeansConfig>(
      "pca-kmeans", "ood", "distance to the nearest k-means centroid in each set's PCA space",
      Input::kEmbeddings, Grid({{"components", {32, 64, 128}}, {"clusters", {16, 32, 64}}})));
  v.push_back(Entry<Rnd, LearnedOodConfig>(
      "rnd", "ood", "random network distillation error, success model minus failure model",
      Input::kEmbeddings, Grid({{"lr", {1e-3, 1e-4}}, {"hidden", {128, 256}}})));
  v.push_back(Entry<LogpZO, LearnedOodConfig>(
      "logpzo", "ood", "flow-matching residual ||h + v(h, 0)||^2, success model minus failure model",
      Input::kEmbeddings, Grid({{"lr", {1e-3, 1e-4}}, {"hidden", {128, 256}}})));
  v.push_back(Entry<ClusterEntropyScorer, ClusterEntropyConfig>(
      "cluster-entropy", "multi-sampling", "entropy of agglomerative clusters of the N samples",
      Input::kSamples, Grid({{"eps", {0.01, 0.05, 0.1, 0.5}}})));
  v.back().recorded_stats_prefix = kRecordedClusterEntropyPrefix;
  v.push_back(Entry<EigenScoreScorer, EigenScoreConfig>(
      "eigenscore", "multi-sampling", "log det of the sample covariance plus eps I",
      Input::kSamples, Grid({{"eps", {1e-6, 1e-4, 1e-3, 1e-2}}})));
  v.push_back(Entry<StacScorer, StacConfig>(
      "stac", "multi-sampling", "RBF MMD^2 between consecutive inferences' overlapping samples",
      Input::kSamples, Grid({{"bandwidth_scale", {0.25, 1.0, 4.0}}})));
  v.push_back(Entry<AceScorer, AceConfig>(
      "ace", "multi-sampling", "per-chunk-step histogram entropy of the samples, summed",
      Input::kSamples, Grid({{"cell", {0.01, 0.03, 0.1}}, {"dims", {0, 3}}})));
  v.push_back(Entry<SafeLstm, SafeConfig>(
      "safe-lstm", "classifier", "LSTM + sigmoid per window, weighted BCE at every window",
      Input::kEmbeddings, Grid({{"lr", {1e-3, 1e-4}}, {"l2", {1e-2, 1e-3}}})));
  v.push_back(Entry<SafeMlp, SafeConfig>(
      "safe-mlp", "classifier", "per-window MLP sigmoid, cumulative sum, asymmetric L1 loss",
      Input::kEmbeddings, Grid({{"lr", {1e-3, 1e-4}}, {"l2", {1e-2, 1e-3}}})));
  v.push_back(TokenEntry("max-nll", "max over action tokens of -log p", TokenStat::kMaxNll, Input::kTokenProb));
  v.push_back(TokenEntry("mean-nll", "mean over action tokens of -log p", TokenStat::kMeanNll, Input::kTokenProb));
  v.push_back(TokenEntry("max-entropy", "max over action tokens of the token entropy",
                         TokenStat::kMaxEntropy, Input::kTokenEntropy));
  v.push_back(TokenEntry("mean-entropy", "mean over action tokens of the token entropy",
                         TokenStat::kMeanEntropy, Input::kTokenEntropy));
  return v;
}
}  // namespace

const std::vector<Method>& Methods() {
  static const std::vector<Method> methods = Build();
  return methods;
}

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const auto& m : Methods()) names.push_back(m.name);
  return names;
}

const Method& FindMethod(const std::string& name) {
  std::string known;
  for (const auto& m : Methods()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw Error("unknown baseline '" + name + "' (known: " + known + ")");
}

std::unique_ptr<detector::FailureScorer> MakeScorer(const std::string& name, const json& config) {
  return FindMethod(name).make(config);
}

std::string NotApplicableReason(const Method& m, const core::Episode& e) {
  switch (m.input) {
    case Input::kEmbeddings:
      return e.embeddings.rows() > 0 && e.embeddings.cols() > 0 ? "" : "no embeddings in this dataset";
    case Input::kSamples:
      if (e.samples.has_value()) return "";
      if (!m.recorded_stats_prefix.empty() && e.sample_stats)
        for (const auto& n : e.sample_stats->names)
          if (n.rfind(m.recorded_stats_prefix, 0) == 0) return "";
      return "no action samples in this dataset";
    case Input::kTokenProb:
      return e.token_prob.has_value() ? "" : "no token statistics in this dataset (token_prob)";
    case Input::kTokenEntropy:
      return e.token_entropy.has_value() ? "" : "no token statistics in this dataset (token_entropy)";
  }
  return "";
}

std::string NotApplicableReason(const std::string& name, const core::Episode& e) {
  return NotApplicableReason(FindMethod(name), e);
}

}  // namespace fdb::baselines
