// The one registry of baselines (STYLE.md 2): a plain list built from each method's name, with
// its input, its default config, its small hyperparameter search space (tuned by bench on seen
// tasks only) and a factory. A method that cannot run on a dataset says why through
// NotApplicableReason, so tables show it as skipped instead of dropping it.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/episode.h"
#include "detector/scorer.h"

namespace fdb::baselines {

// The data a method reads.
enum class Input { kEmbeddings, kSamples, kTokenProb, kTokenEntropy };

struct Method {
  std::string name;
  std::string family;   // "ood", "multi-sampling", "classifier", "token"
  std::string summary;  // one line for tables and docs
  Input input = Input::kEmbeddings;
  // true for methods that need N policy samples per inference (their cost includes N policy
  // calls per step; bench_baselines models it)
  bool multi_sampling = false;
  // for kSamples methods that can also read a recorded per-step statistic in place of the
  // samples (real rollouts keep the cluster entropy as columns of sample_stats.npy): the
  // columns' name prefix; empty when the samples themselves are needed
  std::string recorded_stats_prefix;
  nlohmann::json defaults;                    // every config key with its default
  std::vector<nlohmann::json> search_space;   // configs to try (keys not given take defaults)
  // builds the scorer from a config (null or {} = defaults); unknown keys are fdb::Error
  std::function<std::unique_ptr<detector::FailureScorer>(const nlohmann::json&)> make;
};

// Every baseline, in the paper's table order.
const std::vector<Method>& Methods();
std::vector<std::string> MethodNames();
// Throws fdb::Error listing the known names.
const Method& FindMethod(const std::string& name);
std::unique_ptr<detector::FailureScorer> MakeScorer(const std::string& name,
                                                    const nlohmann::json& config = nullptr);

// "" when the method can run on episodes like `example`, otherwise the reason, e.g.
// "no action samples in this dataset" or "no token statistics in this dataset".
std::string NotApplicableReason(const Method& method, const core::Episode& example);
std::string NotApplicableReason(const std::string& name, const core::Episode& example);

}  // namespace fdb::baselines
