#include "detector/hide_and_seek.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/progress.h"
#include "core/random.h"
#include "nn/adamw.h"
#include "nn/threads.h"

namespace fdb::detector {

using nlohmann::json;

// ---- config ---------------------------------------------------------------------------------

namespace {
// the one list of fields (STYLE.md 9): ToJson and FromJson both walk it
template <typename C, typename V>
void VisitFields(C& c, V&& v) {
  v("backbone", c.backbone);
  v("hidden", c.hidden);
  v("window", c.window);
  v("context", c.context);
  v("epochs", c.epochs);
  v("warmup_epochs", c.warmup_epochs);
  v("batch_size", c.batch_size);
  v("lr", c.lr);
  v("weight_decay", c.weight_decay);
  v("margin_inter", c.margin_inter);
  v("margin_intra", c.margin_intra);
  v("lambda_intra", c.lambda_intra);
  v("loss", c.loss);
  v("onset_proxy", c.onset_proxy);
  v("standardize", c.standardize);
}
}  // namespace

json ToJson(const HnsConfig& c) {
  json j = json::object();
  VisitFields(c, [&](const char* key, const auto& value) { j[key] = value; });
  j["context"] = c.context == 0 ? json("all") : json(c.context);
  return j;
}

HnsConfig HnsConfigFromJson(const json& j) {
  if (!j.is_object()) throw Error("hide-and-seek config: expected a JSON object");
  HnsConfig c;
  std::vector<std::string> known;
  VisitFields(c, [&](const char* key, auto& value) {
    known.push_back(key);
    if (!j.contains(key)) return;
    const json& x = j.at(key);
    using T = std::decay_t<decltype(value)>;
    try {
      if (std::string(key) == "context" && x.is_string()) {
        if (x.get<std::string>() != "all") throw Error("");
        c.context = 0;
        return;
      }
      if constexpr (std::is_same_v<T, bool>) {
        if (!x.is_boolean()) throw Error("");
      } else if constexpr (std::is_same_v<T, std::string>) {
        if (!x.is_string()) throw Error("");
      } else if constexpr (std::is_integral_v<T>) {
        if (!x.is_number_integer()) throw Error("");
      } else {
        if (!x.is_number()) throw Error("");
      }
      value = x.get<T>();
    } catch (const std::exception&) {
      throw Error("hide-and-seek config: bad value for '" + std::string(key) + "': " + x.dump());
    }
  });
  for (const auto& [key, value] : j.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw Error("hide-and-seek config: unknown key '" + key + "'");
  Validate(c);
  return c;
}

void Validate(const HnsConfig& c) {
  auto bad = [](const std::string& field, const std::string& why) {
    throw Error("hide-and-seek config: " + field + " " + why);
  };
  if (c.backbone != "lstm" && c.backbone != "gru" && c.backbone != "transformer" && c.backbone != "mlp")
    bad("backbone", "must be lstm, gru, transformer or mlp, got '" + c.backbone + "'");
  if (c.hidden < 1) bad("hidden", "must be >= 1");
  if (c.window < 1) bad("window", "must be >= 1");
  if (c.context != 0 && c.context != 1 && c.context != 4 && c.context != 8 && c.context != 16)
    bad("context", "must be 1, 4, 8, 16 or \"all\", got " + std::to_string(c.context));
  if (c.epochs < 0) bad("epochs", "must be >= 0");
  if (c.warmup_epochs < 0) bad("warmup_epochs", "must be >= 0");
  if (c.batch_size < 2) bad("batch_size", "must be >= 2 (one failure and one success)");
  if (!(c.lr > 0)) bad("lr", "must be > 0");
  if (!(c.weight_decay >= 0)) bad("weight_decay", "must be >= 0");
  if (!(c.margin_inter >= 0) || !(c.margin_intra >= 0)) bad("margins", "must be >= 0");
  if (!(c.lambda_intra >= 0)) bad("lambda_intra", "must be >= 0");
  if (c.loss != "hide-and-seek" && c.loss != "uniform" && c.loss != "inter-only" &&
      c.loss != "intra-only")
    bad("loss", "must be hide-and-seek, inter-only, intra-only or uniform, got '" + c.loss + "'");
  if (c.onset_proxy != "spike" && c.onset_proxy != "peak" && c.onset_proxy != "oracle")
    bad("onset_proxy", "must be spike, peak or oracle, got '" + c.onset_proxy + "'");
}

std::vector<std::string> HnsPresetNames() {
  return {"default", "openvla-libero", "pi0-libero", "pi05-vlabench", "real-robot"};
}

HnsConfig HnsPreset(const std::string& name) {
  HnsConfig c;  // global table: AdamW 5e-4, wd 0.1, 300 epochs, warmup 50, hidden 256, ctx 16
  if (name == "default" || name == "openvla-libero") {
    c.window = 4, c.margin_inter = 1.0f, c.margin_intra = 0.2f, c.lambda_intra = 0.1f;
  } else if (name == "pi0-libero") {
    c.window = 8, c.margin_inter = 1.0f, c.margin_intra = 0.5f, c.lambda_intra = 5e-3f;
  } else if (name == "pi05-vlabench") {
    c.window = 5, c.margin_inter = 1.0f, c.margin_intra = 0.2f, c.lambda_intra = 0.1f;
  } else if (name == "real-robot") {
    c.weight_decay = 1e-2f, c.context = 8, c.window = 8;
    c.margin_inter = 1.0f, c.margin_intra = 0.2f, c.lambda_intra = 5e-3f;
  } else {
    std::string all;
    for (const auto& n : HnsPresetNames()) all += " " + n;
    throw Error("unknown hide-and-seek preset '" + name + "' (known:" + all + ")");
  }
  return c;
}

// ---- losses ---------------------------------------------------------------------------------

int ProxyOnset(const float* s, int n, int stride) {
  if (n < 2) return -1;
  int best = 1;
  float best_d = s[stride] - s[0];
  for (int t = 2; t < n; ++t) {
    const float d = s[int64_t(t) * stride] - s[int64_t(t - 1) * stride];
    if (d > best_d) best_d = d, best = t;
  }
  return best;
}

LossValue HnsLoss(const nn::Mat& s, int T, int B, const std::vector<int>& lengths,
                  const std::vector<bool>& failed, const HnsConfig& c, bool intra_on, nn::Mat* ds,
                  const std::vector<int>* given_onset) {
  FDB_CHECK(s.rows() == 1 && s.cols() == int64_t(T) * B && int(lengths.size()) == B &&
            int(failed.size()) == B);
  if (ds) ds->setZero(1, s.cols());
  auto at = [&](int t, int b) { return s(0, int64_t(t) * B + b); };
  auto grad = [&](int t, int b, double g) {
    if (ds) (*ds)(0, int64_t(t) * B + b) += float(g);
  };
  LossValue out;
  out.onset.assign(size_t(B), -1);
  std::vector<int> fs, ss;
  for (int b = 0; b < B; ++b) (failed[size_t(b)] ? fs : ss).push_back(b);
  if (c.loss == "uniform") {
    const double hi = 0.5 * (1 + c.margin_inter), lo = 0.5 * (1 - c.margin_inter);
    for (int cls = 0; cls < 2; ++cls) {
      const auto& set = cls == 0 ? fs : ss;
      int64_t steps = 0;
      for (int b : set) steps += lengths[size_t(b)];
      if (!steps) continue;
      for (int b : set)
        for (int t = 0; t < lengths[size_t(b)]; ++t) {
          const double v = cls == 0 ? hi - at(t, b) : at(t, b) - lo;
          if (v > 0) {
            out.inter += 0.5 * v / double(steps);
            grad(t, b, (cls == 0 ? -0.5 : 0.5) / double(steps));
          }
        }
    }
    out.total = out.inter;
    return out;
  }
  // L_inter over all failure x success pairs, on the max over steps of each
  std::vector<int> arg(size_t(B), 0);
  std::vector<double> mx(size_t(B), 0);
  for (int b = 0; b < B; ++b) {
    int best = 0;
    for (int t = 1; t < lengths[size_t(b)]; ++t)
      if (at(t, b) > at(best, b)) best = t;
    arg[size_t(b)] = best;
    mx[size_t(b)] = at(best, b);
  }
  const bool use_inter = c.loss != "intra-only";
  const bool intra_only = c.loss == "intra-only";
  if (intra_only) intra_on = true;
  if (use_inter && !fs.empty() && !ss.empty()) {
    const double w = 1.0 / (double(fs.size()) * double(ss.size()));
    for (int f : fs)
      for (int q : ss) {
        const double v = c.margin_inter - mx[size_t(f)] + mx[size_t(q)];
        if (v > 0) {
          out.inter += w * v;
          grad(arg[size_t(f)], f, -w);
          grad(arg[size_t(q)], q, w);
        }
      }
  }
  // L_intra per failure around the proxy onset (the index is a stop-gradient choice)
  if (!fs.empty()) {
    const double wf = 1.0 / double(fs.size());
    for (int f : fs) {
      const int n = lengths[size_t(f)];
      int k = ProxyOnset(s.data() + f, n, B);
      if (n >= 2 && c.onset_proxy == "peak") {
        k = std::max(1, arg[size_t(f)]);  // t_max, kept in [2, N] (1-based) like t_onset
      } else if (n >= 2 && c.onset_proxy == "oracle" && given_onset &&
                 (*given_onset)[size_t(f)] >= 0) {
        k = std::clamp((*given_onset)[size_t(f)], 1, n - 1);
      }
      out.onset[size_t(f)] = k;
      if (k < 0 || !intra_on || c.loss == "inter-only") continue;
      double post = 0, pre = 0;
      for (int t = k; t < n; ++t) post += at(t, f);
      for (int t = 0; t < k; ++t) pre += at(t, f);
      post /= double(n - k);
      pre /= double(k);
      const double v = c.margin_intra - post + pre;
      if (v > 0) {
        out.intra += wf * v;
        const double g = (intra_only ? 1.0 : c.lambda_intra) * wf;
        for (int t = k; t < n; ++t) grad(t, f, -g / double(n - k));
        for (int t = 0; t < k; ++t) grad(t, f, g / double(k));
      }
    }
  }
  if (intra_only) out.total = out.intra;
  else if (c.loss == "inter-only") out.total = out.inter;
  else out.total = out.inter + (intra_on ? c.lambda_intra * out.intra : 0.0);
  return out;
}

// ---- model ----------------------------------------------------------------------------------

namespace {

// A batch of episodes laid out for the network: with context "all" one network sequence per
// episode; with context k one sequence per (episode, window) holding the last <= k windows.
// The windows are stored once (x = the episodes' windows side by side); `gather` maps each
// column of the time-major [d, T * B] network batch to its window (-1 = padding), so that the
// LSTM and GRU project each window once however many contexts it appears in.
struct Unrolled {
  nn::Mat x;
  std::vector<int64_t> gather;
  int T = 0, B = 0;
  std::vector<std::vector<int64_t>> col;  // col[e][t]: network column holding s_t of episode e
};

// The MLP scores each window on its own, so a context changes nothing but the cost: unrolled
// with context 1 it gives the same scores 16 times cheaper.
int EffectiveContext(const HnsConfig& c) { return c.backbone == "mlp" ? 1 : c.context; }

void Unroll(const std::vector<const nn::Mat*>& seqs, int context, Unrolled& u) {
  const int d = int(seqs[0]->rows());
  int max_n = 0;
  int64_t total = 0;
  std::vector<int64_t> first(seqs.size());
  for (size_t e = 0; e < seqs.size(); ++e) {
    first[e] = total;
    total += seqs[e]->cols();
    max_n = std::max(max_n, int(seqs[e]->cols()));
  }
  u.x.resize(d, total);
  for (size_t e = 0; e < seqs.size(); ++e) u.x.middleCols(first[e], seqs[e]->cols()) = *seqs[e];
  u.col.resize(seqs.size());
  if (context == 0) {
    u.T = max_n;
    u.B = int(seqs.size());
    u.gather.assign(size_t(u.T) * size_t(u.B), -1);
    for (int b = 0; b < u.B; ++b) {
      const int n = int(seqs[size_t(b)]->cols());
      u.col[size_t(b)].resize(size_t(n));
      for (int t = 0; t < n; ++t) {
        u.gather[size_t(t) * size_t(u.B) + size_t(b)] = first[size_t(b)] + t;
        u.col[size_t(b)][size_t(t)] = int64_t(t) * u.B + b;
      }
    }
    return;
  }
  u.T = std::min(context, max_n);
  u.B = int(total);
  u.gather.assign(size_t(u.T) * size_t(u.B), -1);
  int64_t j = 0;
  for (size_t e = 0; e < seqs.size(); ++e) {
    const int n = int(seqs[e]->cols());
    u.col[e].resize(size_t(n));
    for (int t = 0; t < n; ++t, ++j) {
      const int len = std::min(context, t + 1);
      for (int tau = 0; tau < len; ++tau)
        u.gather[size_t(tau) * size_t(u.B) + size_t(j)] = first[e] + t - len + 1 + tau;
      u.col[e][size_t(t)] = int64_t(len - 1) * u.B + j;
    }
  }
}

// Multiply-adds of one training step of the sequence model's GEMMs, forward + backward: the
// LSTM and GRU project (and take dWx of) each distinct window once, and run the recurrence
// (forward, dWh, dh) on every column of the unrolled batch.
double TrainMacs(const nn::SequenceModel& m, const Unrolled& u) {
  const double D = m.in_dim(), H = m.out_dim(), cols = double(u.T) * u.B, distinct = double(u.x.cols());
  if (m.Kind() == "lstm") return 8 * H * D * distinct + 12 * H * H * cols;
  if (m.Kind() == "gru") return 6 * H * D * distinct + 9 * H * H * cols;
  return 3 * m.ForwardMacsPerStep(u.T) * cols;
}

}  // namespace

HideAndSeek::HideAndSeek(HnsConfig config) : config_(std::move(config)) { Validate(config_); }

void HideAndSeek::Build(int input_dim) {
  d_ = input_dim;
  backbone_ = nn::MakeSequenceModel(config_.backbone, input_dim, config_.hidden);
  head_ = std::make_unique<nn::Dense>(config_.hidden, 1, nn::Activation::kSigmoid);
  layout_ = nn::ParamLayout();
  backbone_->Register(layout_);
  head_->Register(layout_, "head");
  params_.assign(size_t(layout_.size()), 0.f);
}

void HideAndSeek::Fit(const std::vector<const core::Episode*>& train, const FitOptions& options) {
  window_ = options.window > 1 ? options.window : config_.window;
  if (train.empty()) throw Error("hide-and-seek: empty training set");
  std::vector<core::MatrixF> windows;
  std::vector<bool> failed;
  std::vector<int> onsets;
  for (const auto* e : train) {
    FDB_CHECK(e != nullptr);
    if (e->embeddings.rows() == 0)
      throw Error("hide-and-seek: training episode " + std::to_string(e->id) + " has no steps");
    try {
      windows.push_back(PoolWindows(e->embeddings, window_));
    } catch (const Error& err) {
      throw Error("hide-and-seek: training episode " + std::to_string(e->id) + ": " + err.what());
    }
    failed.push_back(!e->success);
    onsets.push_back(!e->success && e->onset_step ? *e->onset_step / window_ : -1);
  }
  const int w = window_;
  FitWindows(windows, failed, options, onsets);
  window_ = w;
}

void HideAndSeek::FitWindows(const std::vector<core::MatrixF>& windows, const std::vector<bool>& failed,
                             const FitOptions& options, const std::vector<int>& onset_windows) {
  if (!onset_windows.empty() && onset_windows.size() != windows.size())
    throw Error("hide-and-seek: " + std::to_string(onset_windows.size()) + " onsets for " +
                std::to_string(windows.size()) + " episodes");
  if (window_ == 0) window_ = options.window > 1 ? options.window : config_.window;
  if (windows.empty()) throw Error("hide-and-seek: empty training set");
  FDB_CHECK(windows.size() == failed.size());
  const int d = int(windows[0].cols());
  std::vector<int> fs, ss;
  for (size_t i = 0; i < windows.size(); ++i) {
    if (windows[i].cols() != d)
      throw Error("hide-and-seek: episode " + std::to_string(i) + " has embedding dim " +
                  std::to_string(windows[i].cols()) + ", expected " + std::to_string(d));
    if (windows[i].rows() == 0) throw Error("hide-and-seek: episode " + std::to_string(i) + " has no windows");
    if (!windows[i].allFinite()) throw Error("hide-and-seek: episode " + std::to_string(i) + " has non-finite embeddings");
    (failed[i] ? fs : ss).push_back(int(i));
  }
  if (fs.empty()) throw Error("hide-and-seek: training set has no failures (" + std::to_string(ss.size()) + " successes); both classes are needed");
  if (ss.empty()) throw Error("hide-and-seek: training set has no successes (" + std::to_string(fs.size()) + " failures); both classes are needed");
  Build(d);
  core::Rng init(options.seed, "hns-init");
  backbone_->Init(params_.data(), init);
  head_->Init(params_.data(), init);
  // feature standardisation from the training windows
  mean_.assign(size_t(d), 0.f);
  inv_std_.assign(size_t(d), 1.f);
  if (config_.standardize) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sq = Eigen::VectorXd::Zero(d);
    int64_t n = 0;
    for (const auto& w : windows) {
      sum += w.cast<double>().colwise().sum().transpose();
      sq += w.cast<double>().array().square().colwise().sum().matrix().transpose();
      n += w.rows();
    }
    for (int j = 0; j < d; ++j) {
      const double m = sum[j] / n, var = std::max(0.0, sq[j] / n - m * m);
      mean_[size_t(j)] = float(m);
      inv_std_[size_t(j)] = var > 1e-12 ? float(1.0 / std::sqrt(var)) : 1.f;
    }
  }
  std::vector<nn::Mat> seqs(windows.size());
  const nn::CMapVec mean(mean_.data(), d), scale(inv_std_.data(), d);
  for (size_t i = 0; i < windows.size(); ++i)
    seqs[i] = ((windows[i].transpose().colwise() - mean).array().colwise() * scale.array()).matrix();

  const int old_threads = nn::SetThreads(std::max(1, options.threads));
  const auto start = std::chrono::steady_clock::now();
  nn::AdamWOptions ao;
  ao.lr = config_.lr;
  ao.weight_decay = config_.weight_decay;
  nn::AdamW opt(layout_.size(), ao);
  nn::FloatVector grad(params_.size());
  core::Rng sampler(options.seed, "hns-sampler");
  std::vector<int> fpool, spool;
  size_t fpos = 0, spos = 0;
  auto draw = [&](const std::vector<int>& cls, std::vector<int>& pool, size_t& pos) {
    if (pos >= pool.size()) {
      pool = cls;
      for (size_t i = pool.size(); i-- > 1;) std::swap(pool[i], pool[size_t(sampler.UniformInt(0, int(i)))]);
      pos = 0;
    }
    return pool[pos++];
  };
  const int half = config_.batch_size / 2;
  const int batches = std::max(1, int((windows.size() + size_t(config_.batch_size) - 1) / size_t(config_.batch_size)));
  Unrolled u;
  nn::SeqCache cache;
  nn::Mat y, s, ds_ep, ds, dy, scratch, s_ep;
  std::vector<const nn::Mat*> batch;
  std::vector<int> lengths, bonset;
  std::vector<bool> bfailed;
  stats_ = TrainStats();
  core::ProgressBar bar("hide-and-seek", size_t(config_.epochs), options.quiet);
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    const bool intra_on = epoch >= config_.warmup_epochs;
    double epoch_loss = 0;
    for (int bi = 0; bi < batches; ++bi) {
      batch.clear();
      lengths.clear();
      bfailed.clear();
      bonset.clear();
      for (int k = 0; k < 2 * half; ++k) {
        const bool f = k < half;
        const int idx = f ? draw(fs, fpool, fpos) : draw(ss, spool, spos);
        batch.push_back(&seqs[size_t(idx)]);
        lengths.push_back(int(seqs[size_t(idx)].cols()));
        bfailed.push_back(f);
        bonset.push_back(onset_windows.empty() ? -1 : onset_windows[size_t(idx)]);
      }
      Unroll(batch, EffectiveContext(config_), u);
      backbone_->ForwardGathered(params_.data(), u.x, u.gather, u.T, u.B, y, cache);
      head_->Forward(params_.data(), y, s);
      // gather each episode's curve, time-major over the episodes of the batch
      const int E = int(batch.size());
      const int TE = *std::max_element(lengths.begin(), lengths.end());
      s_ep.setZero(1, int64_t(TE) * E);
      for (int e = 0; e < E; ++e)
        for (int t = 0; t < lengths[size_t(e)]; ++t) s_ep(0, int64_t(t) * E + e) = s(0, u.col[size_t(e)][size_t(t)]);
      const LossValue lv = HnsLoss(s_ep, TE, E, lengths, bfailed, config_, intra_on, &ds_ep, &bonset);
      epoch_loss += lv.total;
      ds.setZero(1, s.cols());
      for (int e = 0; e < E; ++e)
        for (int t = 0; t < lengths[size_t(e)]; ++t) ds(0, u.col[size_t(e)][size_t(t)]) = ds_ep(0, int64_t(t) * E + e);
      std::fill(grad.begin(), grad.end(), 0.f);
      head_->Backward(params_.data(), y, s, ds, grad.data(), &dy, scratch);
      backbone_->BackwardGathered(params_.data(), u.x, u.gather, dy, u.T, u.B, cache, grad.data());
      opt.Step(params_.data(), grad.data());
      stats_.flops += 2.0 * TrainMacs(*backbone_, u);
    }
    stats_.epoch_loss.push_back(epoch_loss / batches);
    bar.Tick();
  }
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nn::SetThreads(old_threads);
}

std::vector<float> HideAndSeek::ScoreWindows(const core::MatrixF& windows) const {
  if (!fitted()) throw Error("hide-and-seek: Score called before Fit or Load");
  if (windows.cols() != d_)
    throw Error("hide-and-seek: embedding dim " + std::to_string(windows.cols()) +
                " does not match the model's " + std::to_string(d_));
  if (windows.rows() == 0) throw Error("hide-and-seek: episode has no windows");
  if (!windows.allFinite()) throw Error("hide-and-seek: non-finite embeddings");
  const nn::CMapVec mean(mean_.data(), d_), scale(inv_std_.data(), d_);
  nn::Mat seq = ((windows.transpose().colwise() - mean).array().colwise() * scale.array()).matrix();
  Unrolled u;
  std::vector<const nn::Mat*> one{&seq};
  Unroll(one, EffectiveContext(config_), u);
  nn::SeqCache cache;
  nn::Mat y, s;
  backbone_->ForwardGathered(params_.data(), u.x, u.gather, u.T, u.B, y, cache);
  head_->Forward(params_.data(), y, s);
  std::vector<float> out(size_t(seq.cols()));
  for (size_t t = 0; t < out.size(); ++t) out[t] = s(0, u.col[0][t]);
  return out;
}

std::vector<float> HideAndSeek::Score(const core::Episode& episode) const {
  if (!fitted()) throw Error("hide-and-seek: Score called before Fit or Load");
  if (episode.embeddings.rows() == 0)
    throw Error("hide-and-seek: episode " + std::to_string(episode.id) + " has no steps");
  if (episode.embeddings.cols() != d_)
    throw Error("hide-and-seek: episode " + std::to_string(episode.id) + " has embedding dim " +
                std::to_string(episode.embeddings.cols()) + ", the model expects " + std::to_string(d_));
  try {
    return ScoreWindows(PoolWindows(episode.embeddings, window_));
  } catch (const Error& e) {
    throw Error("hide-and-seek: episode " + std::to_string(episode.id) + ": " + e.what());
  }
}

// ---- save / load ----------------------------------------------------------------------------

namespace {
constexpr char kMagic[] = "FDBENCH-HIDE-AND-SEEK\n";

uint64_t Fnv1a(const char* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(p[i])) * 1099511628211ull;
  return h;
}
}  // namespace

json BandToJson(const Band& b) {
  json j = {{"method", b.method}, {"alpha", b.alpha}, {"mu", b.mu}, {"sigma", b.sigma}};
  j["h"] = std::isfinite(b.h) ? json(b.h) : json(nullptr);  // null = +inf (never alarms)
  return j;
}

Band BandFromJson(const json& j) {
  Band b;
  try {
    b.method = j.at("method").get<std::string>();
    b.alpha = j.at("alpha").get<double>();
    b.mu = j.at("mu").get<std::vector<float>>();
    b.sigma = j.at("sigma").get<std::vector<float>>();
    b.h = j.at("h").is_null() ? std::numeric_limits<double>::infinity() : j.at("h").get<double>();
  } catch (const json::exception& e) {
    throw Error(std::string("band: ") + e.what());
  }
  if (b.mu.empty() || b.mu.size() != b.sigma.size()) throw Error("band: mu and sigma must be non-empty and of equal length");
  return b;
}

void HideAndSeek::Save(const std::string& path, const std::optional<Band>& band) const {
  if (!fitted()) throw Error("hide-and-seek: Save called before Fit");
  std::string bin;
  auto put = [&](const auto& v) {
    bin.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
  };
  put(params_);
  put(mean_);
  put(inv_std_);
  json h = {{"format_version", kFormatVersion},
            {"config", ToJson(config_)},
            {"input_dim", d_},
            {"window", window_},
            {"param_count", params_.size()},
            {"binary_bytes", bin.size()},
            {"checksum_fnv1a64", std::to_string(Fnv1a(bin.data(), bin.size()))}};
  if (band) h["band"] = BandToJson(*band);
  const std::string header = h.dump();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error("cannot write detector file " + tmp);
    out << kMagic << header.size() << "\n" << header << "\n";
    out.write(bin.data(), std::streamsize(bin.size()));
    if (!out) throw Error("write failed: " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename " + tmp + " to " + path);
}

HideAndSeek::Loaded HideAndSeek::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open detector file " + path);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& why) -> void { throw Error("detector file " + path + ": " + why); };
  const size_t ml = std::strlen(kMagic);
  if (all.compare(0, ml, kMagic) != 0) fail("not a Hide-and-Seek detector (bad magic)");
  const size_t nl = all.find('\n', ml);
  if (nl == std::string::npos) fail("truncated header");
  size_t hlen = 0;
  try {
    hlen = std::stoull(all.substr(ml, nl - ml));
  } catch (...) {
    fail("bad header length");
  }
  if (nl + 1 + hlen + 1 > all.size()) fail("truncated header");
  json h;
  try {
    h = json::parse(all.substr(nl + 1, hlen));
  } catch (const json::exception& e) {
    fail(std::string("corrupt JSON header: ") + e.what());
  }
  Loaded out;
  try {
    const int version = h.at("format_version").get<int>();
    if (version != kFormatVersion)
      fail("format version " + std::to_string(version) + ", this build reads version " + std::to_string(kFormatVersion));
    auto det = std::make_unique<HideAndSeek>(HnsConfigFromJson(h.at("config")));
    const int d = h.at("input_dim").get<int>();
    if (d < 1) fail("input_dim must be >= 1");
    det->window_ = h.at("window").get<int>();
    if (det->window_ < 1) fail("window must be >= 1");
    det->Build(d);
    const size_t pc = h.at("param_count").get<size_t>();
    if (pc != det->params_.size())
      fail("param_count " + std::to_string(pc) + " does not match the configured network (" +
           std::to_string(det->params_.size()) + " for input " + std::to_string(d) + ", hidden " +
           std::to_string(det->config_.hidden) + ")");
    const size_t bytes = (pc + 2 * size_t(d)) * sizeof(float);
    if (h.at("binary_bytes").get<size_t>() != bytes) fail("binary_bytes disagrees with the dimensions");
    const size_t off = nl + 1 + hlen + 1;
    if (all.size() != off + bytes)
      fail("weights are " + std::to_string(all.size() - off) + " bytes, expected " + std::to_string(bytes) + " (truncated or corrupted)");
    if (h.at("checksum_fnv1a64").get<std::string>() != std::to_string(Fnv1a(all.data() + off, bytes)))
      fail("checksum mismatch (corrupted weights)");
    std::vector<float> f(pc + 2 * size_t(d));
    std::memcpy(f.data(), all.data() + off, bytes);  // the payload may be unaligned
    det->params_.assign(f.begin(), f.begin() + std::ptrdiff_t(pc));
    det->mean_.assign(f.begin() + std::ptrdiff_t(pc), f.begin() + std::ptrdiff_t(pc + size_t(d)));
    det->inv_std_.assign(f.begin() + std::ptrdiff_t(pc + size_t(d)), f.end());
    out.detector = std::move(det);
    if (h.contains("band")) out.band = BandFromJson(h.at("band"));
  } catch (const json::exception& e) {
    fail(std::string("bad header field: ") + e.what());
  }
  return out;
}

}  // namespace fdb::detector
