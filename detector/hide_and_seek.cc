#include "detector/hide_and_seek.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/framed.h"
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

// ---- files ----------------------------------------------------------------------------------

namespace {

using core::Framed;
using core::PutFloats;
using core::ReadFramed;
using core::WriteFramed;

constexpr char kMagic[] = "FDBENCH-HIDE-AND-SEEK\n";
constexpr char kCheckpointMagic[] = "FDBENCH-HIDE-AND-SEEK-CHECKPOINT\n";
constexpr int kCheckpointVersion = 1;
}  // namespace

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
  // padded unrolls keep the largest sizes seen so far (see Unroll)
  int cap_T = 0, cap_B = 0;
  int64_t cap_x = 0;
};

// The MLP scores each window on its own, so a context changes nothing but the cost: unrolled
// with context 1 it gives the same scores 16 times cheaper.
int EffectiveContext(const HnsConfig& c) { return c.backbone == "mlp" ? 1 : c.context; }

// With `pad` (training) the batch keeps the largest T, B and distinct-window count seen so far
// (grow-only, in u.cap_*): the extra sequences have zero inputs, no score and no gradient (the
// backward keeps only sequences with one), and the extra windows are zero. Without it, episodes
// of varying length give every training step other matrix sizes, and reallocating the
// activations (about 2 GB at context 16) costs more in page faults than the step's arithmetic.
// The padding changes no value beyond float rounding (padded columns are independent of the
// real ones in the forward pass and absent from the kept backward), but the batch width decides
// which GEMM kernel path a column takes, so the sizes are part of a training checkpoint.
void Unroll(const std::vector<const nn::Mat*>& seqs, int context, Unrolled& u, bool pad = false) {
  const int d = int(seqs[0]->rows());
  int max_n = 0;
  int64_t total = 0;
  std::vector<int64_t> first(seqs.size());
  for (size_t e = 0; e < seqs.size(); ++e) {
    first[e] = total;
    total += seqs[e]->cols();
    max_n = std::max(max_n, int(seqs[e]->cols()));
  }
  int T = context == 0 ? max_n : std::min(context, max_n);
  int B = context == 0 ? int(seqs.size()) : int(total);
  int64_t X = total;
  if (pad) {
    T = u.cap_T = std::max(u.cap_T, T);
    B = u.cap_B = std::max(u.cap_B, B);
    X = u.cap_x = std::max(u.cap_x, X);
  }
  u.x.resize(d, X);  // keeps its memory while the size is unchanged
  for (size_t e = 0; e < seqs.size(); ++e) u.x.middleCols(first[e], seqs[e]->cols()) = *seqs[e];
  if (X > total) u.x.rightCols(X - total).setZero();  // never gathered; zero keeps dWx finite
  u.col.resize(seqs.size());
  u.T = T;
  u.B = B;
  if (context == 0) {
    u.gather.assign(size_t(u.T) * size_t(u.B), -1);
    for (int b = 0; b < int(seqs.size()); ++b) {
      const int n = int(seqs[size_t(b)]->cols());
      u.col[size_t(b)].resize(size_t(n));
      for (int t = 0; t < n; ++t) {
        u.gather[size_t(t) * size_t(u.B) + size_t(b)] = first[size_t(b)] + t;
        u.col[size_t(b)][size_t(t)] = int64_t(t) * u.B + b;
      }
    }
    return;
  }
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
// Multiply-adds of one training step whose backward ran over `kept` of the u.B sequences.
double TrainMacs(const nn::SequenceModel& m, const Unrolled& u, int kept) {
  const double D = m.in_dim(), H = m.out_dim(), cols = double(u.T) * u.B, distinct = double(u.x.cols());
  const double back = double(u.T) * kept;
  if (m.Kind() == "lstm") return 4 * H * D * distinct * (kept ? 2 : 1) + 4 * H * H * cols + 8 * H * H * back;
  if (m.Kind() == "gru") return 3 * H * D * distinct * (kept ? 2 : 1) + 3 * H * H * cols + 6 * H * H * back;
  return m.ForwardMacsPerStep(u.T) * (cols + 2 * back);
}

// The backward pass of a training step over only the sequences whose score has a gradient:
// the max-over-steps losses give one window per success and, in warmup, one per failure, so
// most sliding contexts carry none. Returns how many sequences went through it.
// dy is narrowed in place like the cache (its first T x kept columns are used).
int BackwardKept(const nn::SequenceModel& m, const float* params, const Unrolled& u, const nn::Mat& ds,
                 nn::Mat& dy, nn::SeqCache& cache, float* grad, std::vector<int>& keep,
                 std::vector<int64_t>& gather) {
  keep.clear();
  for (int b = 0; b < u.B; ++b)
    for (int t = 0; t < u.T; ++t)
      if (ds(0, int64_t(t) * u.B + b) != 0.f) {
        keep.push_back(b);
        break;
      }
  if (keep.empty()) return 0;  // zero loss: every gradient is exactly zero
  if (int(keep.size()) == u.B || !m.KeepSequences(keep, u.T, u.B, cache)) {
    m.BackwardGathered(params, u.x, u.gather, dy, u.T, u.B, cache, grad);
    return u.B;
  }
  const int nk = int(keep.size());
  gather.resize(size_t(u.T) * size_t(nk));
  for (int t = 0; t < u.T; ++t)
    for (int j = 0; j < nk; ++j)
      gather[size_t(t) * size_t(nk) + size_t(j)] = u.gather[size_t(int64_t(t) * u.B + keep[size_t(j)])];
  nn::KeepColumns(dy, keep, u.T, u.B);  // no copy: a [H, T x kept] matrix would be reallocated every step
  m.BackwardGathered(params, u.x, gather, dy, u.T, nk, cache, grad);
  return nk;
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
  std::vector<const nn::Mat*> batch;
  std::vector<int> lengths, bonset, keep;
  std::vector<bool> bfailed;
  // a balanced minibatch: `half` failures then `half` successes, each class drawn without
  // replacement from a reshuffled pool
  auto draw_batch = [&] {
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
  };
  stats_ = TrainStats();

  // resume: parameters, optimiser and statistics from the checkpoint; the sampler's draws of
  // the finished epochs are replayed (they depend on nothing else)
  const std::string fit_key = FitKey(failed, onset_windows, seqs, options.seed);
  int first_epoch = 0;
  // the padded batch sizes reached so far travel with the checkpoint: they decide which GEMM
  // code path each column takes, so a resumed fit needs them for the same bits
  std::array<int64_t, 3> caps{0, 0, 0};
  if (!options.checkpoint.empty()) first_epoch = ResumeCheckpoint(options.checkpoint, fit_key, opt, caps);
  for (int e = 0; e < first_epoch; ++e)
    for (int bi = 0; bi < batches; ++bi) draw_batch();
  const double seconds_before = stats_.seconds;
  stats_.resumed_seconds = seconds_before;
  auto last_save = std::chrono::steady_clock::now();

  Unrolled u;
  u.cap_T = int(caps[0]);
  u.cap_B = int(caps[1]);
  u.cap_x = caps[2];
  nn::SeqCache cache;
  nn::Mat y, s, ds_ep, ds, dy, scratch, s_ep;
  std::vector<int64_t> keep_gather;
  core::ProgressBar bar(first_epoch ? "hide-and-seek (resumed at epoch " + std::to_string(first_epoch) + ")"
                                    : std::string("hide-and-seek"),
                        size_t(config_.epochs - first_epoch), options.quiet);
  auto epoch_start = std::chrono::steady_clock::now();
  for (int epoch = first_epoch; epoch < config_.epochs; ++epoch) {
    const bool intra_on = epoch >= config_.warmup_epochs;
    double epoch_loss = 0;
    for (int bi = 0; bi < batches; ++bi) {
      draw_batch();
      Unroll(batch, EffectiveContext(config_), u, /*pad=*/true);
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
      const int kept = BackwardKept(*backbone_, params_.data(), u, ds, dy, cache, grad.data(), keep, keep_gather);
      opt.Step(params_.data(), grad.data());
      stats_.flops += 2.0 * TrainMacs(*backbone_, u, kept);
      stats_.sequences += u.B;
      stats_.sequences_backward += kept;
    }
    stats_.epoch_loss.push_back(epoch_loss / batches);
    bar.Tick();
    const auto now = std::chrono::steady_clock::now();
    stats_.epoch_seconds.push_back(std::chrono::duration<double>(now - epoch_start).count());
    epoch_start = now;
    stats_.seconds = seconds_before + std::chrono::duration<double>(now - start).count();
    const bool stop = options.stop_after_epochs > 0 && epoch + 1 - first_epoch >= options.stop_after_epochs &&
                      epoch + 1 < config_.epochs;
    if (!options.checkpoint.empty() && epoch + 1 < config_.epochs &&
        (stop || std::chrono::duration<double>(now - last_save).count() >= options.checkpoint_seconds)) {
      SaveCheckpoint(options.checkpoint, fit_key, epoch + 1, opt, {u.cap_T, u.cap_B, u.cap_x});
      last_save = now;
    }
    if (stop) {
      nn::SetThreads(old_threads);
      d_ = 0;  // not fitted
      throw Error("hide-and-seek: stopped after epoch " + std::to_string(epoch + 1) + " of " +
                  std::to_string(config_.epochs) +
                  (options.checkpoint.empty() ? std::string() : "; progress saved in " + options.checkpoint));
    }
  }
  stats_.seconds = seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nn::SetThreads(old_threads);
  if (!options.checkpoint.empty()) {
    std::error_code ec;
    std::filesystem::remove(options.checkpoint, ec);  // the finished fit supersedes it
  }
}

// A fingerprint of one fit's inputs: its data (labels, lengths, onsets, the standardisation
// statistics of every training window and a few values of each sequence) and seed.
std::string HideAndSeek::FitKey(const std::vector<bool>& failed, const std::vector<int>& onsets,
                                const std::vector<nn::Mat>& seqs, uint64_t seed) const {
  std::string k = "seed " + std::to_string(seed) + " n " + std::to_string(seqs.size()) + "\n";
  for (size_t i = 0; i < seqs.size(); ++i) {
    k += std::to_string(failed[i]) + ":" + std::to_string(seqs[i].cols()) + ":" +
         std::to_string(onsets.empty() ? -1 : onsets[i]) + ",";
    PutFloats(k, seqs[i].data(), size_t(std::min<int64_t>(seqs[i].size(), 8)));
  }
  PutFloats(k, mean_.data(), mean_.size());
  PutFloats(k, inv_std_.data(), inv_std_.size());
  return core::HashHex(k);
}

void HideAndSeek::SaveCheckpoint(const std::string& path, const std::string& fit_key, int epochs_done,
                                 const nn::AdamW& opt, const std::array<int64_t, 3>& caps) const {
  std::string bin;
  PutFloats(bin, params_.data(), params_.size());
  PutFloats(bin, opt.first_moment().data(), size_t(opt.first_moment().size()));
  PutFloats(bin, opt.second_moment().data(), size_t(opt.second_moment().size()));
  json h = {{"format_version", kCheckpointVersion},
            {"config", ToJson(config_)},
            {"input_dim", d_},
            {"window", window_},
            {"param_count", params_.size()},
            {"fit_key", fit_key},
            {"epochs_done", epochs_done},
            {"optimizer_steps", opt.steps()},
            {"unroll_caps", caps},
            {"epoch_loss", stats_.epoch_loss},
            {"epoch_seconds", stats_.epoch_seconds},
            {"seconds", stats_.seconds},
            {"flops", stats_.flops},
            {"sequences", stats_.sequences},
            {"sequences_backward", stats_.sequences_backward}};
  WriteFramed(path, kCheckpointMagic, std::move(h), bin);
}

int HideAndSeek::ResumeCheckpoint(const std::string& path, const std::string& fit_key, nn::AdamW& opt,
                                  std::array<int64_t, 3>& caps) {
  if (!std::filesystem::exists(path)) return 0;
  try {
    auto fail = [&](const std::string& why) -> void { throw Error(why); };
    const Framed f = ReadFramed(path, kCheckpointMagic, "checkpoint", fail);
    const json& h = f.header;
    const size_t pc = params_.size();
    if (h.at("format_version").get<int>() != kCheckpointVersion) fail("another format version");
    if (h.at("config") != ToJson(config_)) fail("written by a fit with another configuration");
    if (h.at("fit_key").get<std::string>() != fit_key) fail("written by a fit on other data or with another seed");
    if (h.at("input_dim").get<int>() != d_ || h.at("window").get<int>() != window_ ||
        h.at("param_count").get<size_t>() != pc || h.at("binary_bytes").get<size_t>() != 3 * pc * sizeof(float))
      fail("dimensions differ");
    const int done = h.at("epochs_done").get<int>();
    const auto loss = h.at("epoch_loss").get<std::vector<double>>();
    const int64_t steps = h.at("optimizer_steps").get<int64_t>();
    const auto saved_caps = h.at("unroll_caps").get<std::array<int64_t, 3>>();
    TrainStats st;
    st.epoch_loss = loss;
    st.epoch_seconds = h.at("epoch_seconds").get<std::vector<double>>();
    st.seconds = h.at("seconds").get<double>();
    st.flops = h.at("flops").get<double>();
    st.sequences = h.at("sequences").get<int64_t>();
    st.sequences_backward = h.at("sequences_backward").get<int64_t>();
    if (done < 1 || done >= config_.epochs || loss.size() != size_t(done) ||
        st.epoch_seconds.size() != size_t(done) || steps < 0)
      fail("bad epoch count");
    // every check passed: only now overwrite the freshly initialised state
    nn::Vec m(static_cast<Eigen::Index>(pc)), v(static_cast<Eigen::Index>(pc));
    f.TakeFloats(0, pc, params_.data());
    f.TakeFloats(pc, pc, m.data());
    f.TakeFloats(2 * pc, pc, v.data());
    opt.Restore(m, v, steps);
    stats_ = st;
    caps = saved_caps;
    return done;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: hide-and-seek: ignoring checkpoint %s (%s); training from the start\n",
                 path.c_str(), e.what());
    return 0;
  }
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
  PutFloats(bin, params_.data(), params_.size());
  PutFloats(bin, mean_.data(), mean_.size());
  PutFloats(bin, inv_std_.data(), inv_std_.size());
  json h = {{"format_version", kFormatVersion},
            {"config", ToJson(config_)},
            {"input_dim", d_},
            {"window", window_},
            {"param_count", params_.size()}};
  if (band) h["band"] = BandToJson(*band);
  WriteFramed(path, kMagic, std::move(h), bin);
}

HideAndSeek::Loaded HideAndSeek::Load(const std::string& path) {
  auto fail = [&](const std::string& why) -> void { throw Error("detector file " + path + ": " + why); };
  const Framed f = ReadFramed(path, kMagic, "detector file", fail);
  const json& h = f.header;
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
    if (h.at("binary_bytes").get<size_t>() != (pc + 2 * size_t(d)) * sizeof(float))
      fail("binary_bytes disagrees with the dimensions");
    f.TakeFloats(0, pc, det->params_.data());
    det->mean_.resize(size_t(d));
    det->inv_std_.resize(size_t(d));
    f.TakeFloats(pc, size_t(d), det->mean_.data());
    f.TakeFloats(pc + size_t(d), size_t(d), det->inv_std_.data());
    out.detector = std::move(det);
    if (h.contains("band")) out.band = BandFromJson(h.at("band"));
  } catch (const json::exception& e) {
    fail(std::string("bad header field: ") + e.what());
  }
  return out;
}

}  // namespace fdb::detector
