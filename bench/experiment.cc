#include "bench/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>

#include "baselines/registry.h"
#include "core/error.h"
#include "core/files.h"
#include "core/npy.h"
#include "core/random.h"
#include "detector/hide_and_seek.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kCacheVersion = 1;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string CacheKey(const MethodRun& run, const Split& split,
                     const std::vector<const core::Episode*>& episodes, const RunContext& ctx) {
  json k = {{"version", kCacheVersion}, {"dataset", ctx.dataset_key}, {"method", run.method},
            {"config", run.config},     {"layer", run.layer},         {"window", ctx.window},
            {"split", split.ToJson(episodes)}};
  return run.method + "_" + core::HashHex(k.dump());
}

bool LoadCached(const std::string& stem, size_t n_episodes, ScoreSet& s) {
  if (!fs::exists(stem + ".json") || !fs::exists(stem + ".npy")) return false;
  try {
    const json j = json::parse(core::ReadFile(stem + ".json"));
    const core::NpyArray a = core::ReadNpy(stem + ".npy");
    const auto lengths = j.at("lengths").get<std::vector<int64_t>>();
    if (lengths.size() != n_episodes) return false;
    int64_t total = 0;
    for (int64_t l : lengths) total += l;
    if (a.f32.size() != size_t(total)) return false;
    s.curves.clear();
    int64_t off = 0;
    for (int64_t l : lengths) {
      s.curves.emplace_back(a.f32.begin() + off, a.f32.begin() + off + l);
      off += l;
    }
    s.fit_seconds = j.at("fit_seconds").get<double>();
    s.score_seconds = j.at("score_seconds").get<double>();
    s.scored_steps = j.at("scored_steps").get<int64_t>();
    if (j.contains("model")) s.model_path = j.at("model").get<std::string>();
    if (!s.model_path.empty() && !fs::exists(s.model_path)) s.model_path.clear();
    return true;
  } catch (const std::exception&) {
    return false;  // a corrupt cache entry is recomputed, never trusted
  }
}

void StoreCached(const std::string& stem, const ScoreSet& s) {
  std::vector<float> flat;
  std::vector<int64_t> lengths;
  for (const auto& c : s.curves) {
    flat.insert(flat.end(), c.begin(), c.end());
    lengths.push_back(int64_t(c.size()));
  }
  json j = {{"label", s.label},           {"method", s.method},
            {"config", s.config},         {"layer", s.layer},
            {"split_seed", s.split_seed}, {"window", s.window},
            {"fit_seconds", s.fit_seconds}, {"score_seconds", s.score_seconds},
            {"scored_steps", s.scored_steps}, {"lengths", lengths}};
  if (!s.model_path.empty()) j["model"] = s.model_path;
  // the arrays first, the JSON last: a JSON without its .npy is never read as complete
  core::WriteFileAtomic(stem + ".npy", core::EncodeNpy(core::NpyDtype::kFloat32, {int64_t(flat.size())}, flat.data()));
  core::WriteFileAtomic(stem + ".json", j.dump(1));
}

// The embeddings a method sees: the episode itself, or a copy with layer l as the embedding.
std::vector<core::Episode> LayerView(const std::vector<const core::Episode*>& episodes, int layer) {
  std::vector<core::Episode> out(episodes.size());
  for (size_t i = 0; i < episodes.size(); ++i) {
    const core::Episode& e = *episodes[i];
    if (!e.layers)
      throw Error("episode " + std::to_string(e.id) + " has no per-layer features (collect with --layers)");
    const auto& L = *e.layers;
    if (layer >= L.shape[1])
      throw Error("layer " + std::to_string(layer) + " out of range: episodes have " + std::to_string(L.shape[1]));
    core::Episode& c = out[i];
    c.id = e.id;
    c.task = e.task;
    c.seed = e.seed;
    c.success = e.success;
    c.length = e.length;
    c.onset_step = e.onset_step;
    c.failure_type = e.failure_type;
    const int64_t T = L.shape[0], d = L.shape[2];
    c.embeddings.resize(T, d);
    for (int64_t t = 0; t < T; ++t)
      std::copy_n(L.data.data() + (t * L.shape[1] + layer) * d, d, c.embeddings.data() + t * d);
    c.actions = e.actions;
  }
  return out;
}

}  // namespace

std::string DatasetKey(const std::vector<const core::Episode*>& episodes, const std::string& suite,
                       const std::string& policy) {
  std::ostringstream k;
  k.precision(9);
  k << suite << '|' << policy;
  for (const auto* e : episodes) {
    k << '|' << e->id << ':' << e->seed << ':' << e->success << ':' << e->length << ':' << e->embeddings.cols();
    // a few values of the data itself, so that re-collected data with the same ids differs
    if (e->embeddings.size())
      k << ':' << e->embeddings(0, 0) << ',' << e->embeddings(e->embeddings.rows() - 1, e->embeddings.cols() - 1);
  }
  return core::HashHex(k.str());
}

std::string CacheEntry(const MethodRun& run, const Split& split, const std::vector<const core::Episode*>& episodes,
                       const RunContext& ctx) {
  if (ctx.cache_dir.empty()) return "";
  return (fs::path(ctx.cache_dir) / CacheKey(run, split, episodes, ctx)).string();
}

bool Finished(const MethodRun& run, const Split& split, const std::vector<const core::Episode*>& episodes,
              const RunContext& ctx) {
  if (episodes.empty()) return true;
  if (run.method != "hide-and-seek" && !baselines::NotApplicableReason(run.method, *episodes.front()).empty())
    return true;
  const std::string stem = CacheEntry(run, split, episodes, ctx);
  ScoreSet s;
  return !stem.empty() && LoadCached(stem, episodes.size(), s);
}

ScoreSet RunMethod(const MethodRun& run, const std::vector<const core::Episode*>& episodes,
                   const Split& split, const RunContext& ctx) {
  ScoreSet s;
  s.label = run.label;
  s.method = run.method;
  s.config = run.config;
  s.layer = run.layer;
  s.split_seed = split.seed;
  s.window = ctx.window;
  if (episodes.empty()) throw Error("RunMethod: no episodes");
  if (run.method != "hide-and-seek") {
    const std::string why = baselines::NotApplicableReason(run.method, *episodes.front());
    if (!why.empty()) {
      s.skipped = why;
      return s;
    }
  }
  const std::string stem = CacheEntry(run, split, episodes, ctx);
  if (!stem.empty() && LoadCached(stem, episodes.size(), s)) return s;
  try {
    std::vector<core::Episode> view;
    std::vector<const core::Episode*> eps = episodes;
    if (run.layer >= 0) {
      view = LayerView(episodes, run.layer);
      for (size_t i = 0; i < view.size(); ++i) eps[i] = &view[i];
    }
    std::vector<const core::Episode*> train;
    for (int i : split.train) train.push_back(eps[size_t(i)]);
    detector::FitOptions fo;
    fo.window = ctx.window;
    fo.seed = core::StreamKey(split.seed, "fit/" + run.method);
    fo.threads = ctx.threads;
    fo.quiet = ctx.quiet;
    if (!stem.empty()) fo.checkpoint = stem + ".ckpt";  // a killed Hide-and-Seek fit resumes from here
    fo.checkpoint_seconds = ctx.checkpoint_seconds;
    std::unique_ptr<detector::FailureScorer> scorer;
    detector::HideAndSeek* hns = nullptr;
    if (run.method == "hide-and-seek") {
      detector::HnsConfig c = run.config.is_null() ? detector::HnsConfig{} : detector::HnsConfigFromJson(run.config);
      c.window = ctx.window;
      auto h = std::make_unique<detector::HideAndSeek>(c);
      hns = h.get();
      scorer = std::move(h);
    } else {
      scorer = baselines::MakeScorer(run.method, run.config);
    }
    auto t0 = std::chrono::steady_clock::now();
    scorer->Fit(train, fo);
    s.fit_seconds = Seconds(t0);
    if (hns) s.fit_seconds += hns->stats().resumed_seconds;  // the parts before a kill count too
    t0 = std::chrono::steady_clock::now();
    s.curves.resize(eps.size());
    for (size_t i = 0; i < eps.size(); ++i) {
      s.curves[i] = scorer->Score(*eps[i]);
      s.scored_steps += eps[i]->length;
      const size_t want = size_t(detector::NumWindows(int(eps[i]->embeddings.rows()), ctx.window));
      if (s.curves[i].size() != want)
        throw Error(run.method + " returned " + std::to_string(s.curves[i].size()) + " scores for episode " +
                    std::to_string(eps[i]->id) + ", expected " + std::to_string(want) + " windows");
      for (float v : s.curves[i])
        if (!std::isfinite(v))
          throw Error(run.method + " returned a non-finite score for episode " + std::to_string(eps[i]->id));
    }
    s.score_seconds = Seconds(t0);
    if (!stem.empty()) {
      if (hns) {
        s.model_path = stem + ".hns";
        hns->Save(s.model_path);
      }
      StoreCached(stem, s);
    }
  } catch (const std::exception& e) {
    s.curves.clear();
    s.error = e.what();
  }
  return s;
}

const char* ThresholdName(Threshold t) {
  switch (t) {
    case Threshold::kFunctional: return "functional";
    case Threshold::kSplit: return "split";
    case Threshold::kFixed: return "fixed";
  }
  return "?";
}

int OnsetWindow(const core::Episode& e, int window) {
  if (e.success || !e.onset_step) return -1;
  return *e.onset_step / window;
}

detector::Band FitBand(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
                       const Split& split, bool unseen, double alpha, const EvalOptions& options) {
  FDB_CHECK(s.ok());
  std::vector<std::vector<float>> calib;
  for (int i : unseen ? split.eval_seen : split.calib)
    if (episodes[size_t(i)]->success) calib.push_back(s.curves[size_t(i)]);
  switch (options.threshold) {
    case Threshold::kFixed: return detector::FixedBand(options.fixed);
    case Threshold::kSplit:
      if (calib.empty()) break;
      return detector::FitSplitConformal(calib, alpha, options.small);
    case Threshold::kFunctional: {
      if (calib.empty()) break;
      detector::BandOptions bo;
      bo.seed = core::StreamKey(options.band_seed ^ split.seed, unseen ? "band/unseen" : "band/seen");
      bo.small = options.small;
      return detector::FitFunctionalBand(calib, alpha, bo);
    }
  }
  detector::Band never = detector::FixedBand(0);
  never.h = std::numeric_limits<double>::infinity();
  never.sigma = {1.f};
  never.warning = "no calibration successes";
  return never;
}

namespace {

// The curves, labels and onset windows of one evaluation set.
struct EvalSet {
  std::vector<std::vector<float>> curves;
  std::vector<bool> failed;
  std::vector<int> onsets;
};
EvalSet Gather(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
               const std::vector<int>& idx) {
  EvalSet e;
  for (int i : idx) {
    e.curves.push_back(s.curves[size_t(i)]);
    e.failed.push_back(!episodes[size_t(i)]->success);
    e.onsets.push_back(OnsetWindow(*episodes[size_t(i)], s.window));
  }
  return e;
}

}  // namespace

ScoreSet OnScale(const ScoreSet& s, ScoreScale scale) {
  ScoreSet out = s;
  if (scale == ScoreScale::kProbability) return out;
  for (auto& curve : out.curves)
    for (float& v : curve) {
      const double p = std::clamp(double(v), kLogitClamp, 1.0 - kLogitClamp);
      v = float(std::log(p / (1.0 - p)));
    }
  return out;
}

SplitResult Evaluate(const ScoreSet& scored, const std::vector<const core::Episode*>& episodes,
                     const Split& split, const EvalOptions& options) {
  SplitResult r;
  if (!scored.ok()) return r;
  // a fixed threshold stays on the probability scale
  const bool rescale = options.scale != ScoreScale::kProbability && options.threshold != Threshold::kFixed;
  const ScoreSet rescaled = rescale ? OnScale(scored, options.scale) : ScoreSet{};
  const ScoreSet& s = rescale ? rescaled : scored;
  for (int pass = 0; pass < 2; ++pass) {
    const bool unseen = pass == 1;
    const EvalSet e = Gather(s, episodes, unseen ? split.eval_unseen : split.eval_seen);
    std::vector<detector::Metrics> per_alpha;
    std::vector<detector::Band> bands;
    for (double a : options.alphas) {
      bands.push_back(FitBand(s, episodes, split, unseen, a, options));
      if (!bands.back().warning.empty()) ++r.fallbacks;
      per_alpha.push_back(detector::Evaluate(e.curves, e.failed, bands.back(), e.onsets, options.patience));
    }
    const detector::Metrics m = detector::Average(per_alpha);
    (unseen ? r.unseen : r.seen) = m;
    if (!options.field_metrics || e.curves.empty()) continue;
    FieldResult& f = unseen ? r.unseen_field : r.seen_field;
    f.threshold_free = detector::ThresholdFreeMetrics(e.curves, e.failed);
    f.tpr_ci = detector::Wilson(m.tpr, m.positives);
    f.tnr_ci = detector::Wilson(m.tnr, m.negatives);
    f.bacc_ci = detector::BootstrapBacc(e.curves, e.failed, bands, options.bootstrap_resamples,
                                        core::StreamKey(split.seed, unseen ? "bootstrap/unseen" : "bootstrap/seen"),
                                        0.95, options.patience);
    // false alarms pooled over the alphas: every alarming success at every alpha
    double sum = 0, ss = 0;
    int n = 0;
    for (const detector::Band& b : bands) {
      const detector::AlarmTiming t = detector::FalseAlarmTiming(e.curves, e.failed, b, options.patience);
      if (t.n == 0) continue;
      // combine the per-alpha means and variances into the pooled ones
      const double var = t.n >= 2 ? t.sd * t.sd : 0.0;
      ss += (t.n - 1) * var + t.n * t.mean * t.mean;
      sum += t.n * t.mean;
      n += t.n;
    }
    f.false_alarms.n = n;
    if (n > 0) f.false_alarms.mean = sum / n;
    if (n >= 2) f.false_alarms.sd = std::sqrt(std::max(0.0, (ss - n * f.false_alarms.mean * f.false_alarms.mean) / (n - 1)));
  }
  return r;
}

std::vector<detector::TradeoffPoint> UnseenTradeoff(const ScoreSet& s,
                                                    const std::vector<const core::Episode*>& episodes,
                                                    const Split& split) {
  std::vector<detector::TradeoffPoint> out;
  if (!s.ok()) return out;
  const EvalSet e = Gather(s, episodes, split.eval_unseen);
  for (double a : detector::AlphaGrid()) {
    const detector::Band b = FitBand(s, episodes, split, true, a);
    out.push_back({a, detector::Evaluate(e.curves, e.failed, b, e.onsets)});
  }
  return out;
}

MeanSd Summarize(const std::vector<double>& values) {
  MeanSd m;
  double sum = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++m.n;
  if (m.n == 0) return {kNaN, kNaN, 0};
  m.mean = sum / m.n;
  if (m.n < 2) {
    m.sd = kNaN;
    return m;
  }
  double sq = 0;
  for (double v : values)
    if (std::isfinite(v)) sq += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(sq / (m.n - 1));
  return m;
}

void ExportScores(const ScoreSet& s, const std::vector<const core::Episode*>& episodes,
                  const Split& split, const std::string& dir, const std::string& stem) {
  if (!s.ok()) return;
  size_t nmax = 0;
  for (const auto& c : s.curves) nmax = std::max(nmax, c.size());
  std::vector<float> padded(s.curves.size() * nmax);
  for (size_t i = 0; i < s.curves.size(); ++i)
    for (size_t t = 0; t < nmax; ++t) padded[i * nmax + t] = s.curves[i][std::min(t, s.curves[i].size() - 1)];
  json eps = json::array();
  for (size_t i = 0; i < episodes.size(); ++i) {
    const auto* e = episodes[i];
    json je = {{"id", e->id}, {"task", e->task}, {"success", e->success}, {"length", e->length},
               {"windows", s.curves[i].size()}};
    je["onset_window"] = OnsetWindow(*e, s.window) >= 0 ? json(OnsetWindow(*e, s.window)) : json(nullptr);
    eps.push_back(je);
  }
  json bands = json::array();
  for (int pass = 0; pass < 2; ++pass) {
    const bool unseen = pass == 1;
    for (double a : detector::ReportAlphas()) {
      const detector::Band b = FitBand(s, episodes, split, unseen, a);
      json alarms = json::object();
      for (int i : unseen ? split.eval_unseen : split.eval_seen)
        alarms[std::to_string(episodes[size_t(i)]->id)] = detector::FirstAlarm(s.curves[size_t(i)], b);
      json jb = detector::BandToJson(b);
      bands.push_back({{"evaluation", unseen ? "unseen" : "seen"}, {"alpha", a}, {"band", jb},
                       {"first_alarm_window", alarms}});
    }
  }
  json j = {{"format", "fdbench-scores"}, {"version", 1},
            {"method", s.method},          {"label", s.label},
            {"config", s.config},          {"layer", s.layer},
            {"window", s.window},          {"split", split.ToJson(episodes)},
            {"rows", {{"train", split.train}, {"calib", split.calib},
                      {"eval_seen", split.eval_seen}, {"eval_unseen", split.eval_unseen}}},
            {"episodes", eps},             {"bands", bands},
            {"curves_file", stem + ".npy"}};
  const std::string base = (fs::path(dir) / stem).string();
  core::WriteFileAtomic(base + ".npy", core::EncodeNpy(core::NpyDtype::kFloat32,
                                                        {int64_t(s.curves.size()), int64_t(nmax)}, padded.data()));
  core::WriteFileAtomic(base + ".json", j.dump(1));
}

}  // namespace fdb::bench
