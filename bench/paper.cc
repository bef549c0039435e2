#include "bench/paper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "baselines/registry.h"
#include "bench/closed_loop.h"
#include "bench/cluster.h"
#include "bench/collect.h"
#include "bench/experiment.h"
#include "bench/latent.h"
#include "bench/plot.h"
#include "bench/provenance.h"
#include "bench/report.h"
#include "bench/score_files.h"
#include "bench/table.h"
#include "bench/work_items.h"
#include "core/dir_lock.h"
#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "detector/hide_and_seek.h"
#include "detector/monitor.h"
#include "policies/registry.h"
#include "policies/replay/replay.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- presets ---------------------------------------------------------------------------------

std::vector<std::string> PresetNames() { return {"tiny", "quick", "full"}; }

Preset GetPreset(const std::string& name) {
  Preset p;
  p.name = name;
  p.margins_inter = {0.2f, 0.5f, 1.0f};
  p.margins_intra = {0.2f, 0.5f, 1.0f};
  p.windows = {1, 2, 4, 8, 16};
  if (name == "tiny") {
    // CI: every method, every table and figure once, on a handful of episodes
    p.episodes_per_task = 4;
    p.seeds = 1;
    p.epochs = 2, p.warmup = 1;
    p.baseline_epoch_scale = 0.05;
    p.ablation_seeds = 1;
    p.ablation_epochs = 2, p.ablation_warmup = 1;
    p.tune = false;
    p.margins_inter = {0.5f, 1.0f};
    p.margins_intra = {0.2f, 0.5f};
    p.windows = {4, 8};
    p.layers = {0, -1};
    p.videos_per_task = 1;
    // one task's: the report's strips and videos are of task 1's (task 0's first episode is a
    // training episode of split seed 0); a second task's videos cost CI 6 renders a run
    p.video_tasks = {1};
    p.closed_loop_episodes = 1;
    p.closed_loop_tasks = {0, 1};
    p.closed_loop_alphas = {0.1, 0.5};
    p.xarm_episodes_per_task = 6;
  } else if (name == "quick") {
    // the README's main job: all tables at reduced scale. 25 episodes per task give each
    // split about 8 calibration successes, which a functional band at alpha 0.15 needs
    // (docs/protocol.md, "Presets"); 60 epochs brought the competence stand-ins' Hide-and-Seek
    // within 0.1 bACC of their full preset's (one split seed does not promise that on the
    // learned policies: docs/protocol.md). The refitting ablations run on pi0 only.
    p.episodes_per_task = 25;
    // pi05-bc succeeds on about a third of VLABench's starts: 40 a task give its splits the
    // calibration successes that 25 give the LIBERO-10 policies (35 give as many, 4 a seen task,
    // but would save at most about 26 s of collecting: docs/protocol.md)
    p.vlabench_episodes_per_task = 40;
    p.seeds = 1;
    p.epochs = 60, p.warmup = 1;
    p.baseline_epoch_scale = 0.2;
    p.ablation_seeds = 1;
    p.ablation_epochs = 2, p.ablation_warmup = 1;
    p.ablation_libero = {1};
    p.tune = false;
    p.margins_inter = {0.5f, 1.0f};
    p.margins_intra = {0.2f, 0.5f};
    p.windows = {4, 8};
    p.layers = {0, 4, -1};
    p.videos_per_task = 1;
    p.video_tasks = {0, 1, 2};
    // one fresh episode of half the tasks on every alpha: 73 s of the 20 minutes, where one of
    // every task took 139 s and two 227 s (2026-12-25, docs/protocol.md)
    p.closed_loop_episodes = 1;
    p.closed_loop_tasks = {0, 1, 2, 3, 4};
    p.closed_loop_alphas = AssistanceAlphas();
    // the paper's 40: at 20 every band of Table 3 falls back to the largest calibration score
    // (docs/protocol.md), at 10 the stand-in's KITCHEN successes (80 %) leave split seed 0's
    // training episodes without a failure
    p.xarm_episodes_per_task = 40;
  } else if (name == "full") {
    // paper scale for Tables 1 and 2; the ablations run one seed (each table says so)
    p.episodes_per_task = 50;
    p.seeds = 3;
    p.epochs = 300, p.warmup = 50;
    p.baseline_epoch_scale = 1.0;
    p.ablation_seeds = 1;
    p.ablation_epochs = 100, p.ablation_warmup = 17;
    p.tune = true;
    p.videos_per_task = 1;
    p.video_tasks = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    p.closed_loop_episodes = 10;
    p.closed_loop_alphas = AssistanceAlphas();
  } else {
    throw Error("unknown preset '" + name + "' (known: tiny, quick, full)");
  }
  return p;
}

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- datasets --------------------------------------------------------------------------------

struct Data {
  std::string suite, policy, name;  // name: "libero10-openvla"
  std::string dir;
  policies::ReplayData rd;
  std::vector<const core::Episode*> eps;
  std::string hns_preset;
  int window = 4;
  int hz = 20;
  RunContext ctx;
  std::vector<Split> splits;          // the main tables' seeds
  double success_rate = 0;
  // the engine shift (ShiftData): the dataset a method is fitted on and the one it is evaluated
  // on, whose episodes this one holds in that order; empty for a collected dataset
  std::vector<Data*> parts;
  std::vector<std::string> dropped_splits;  // split seeds Pipeline::Splits left out, and why
  std::string Title() const { return policy + " (SR " + Fmt(100 * success_rate, 1) + "%)"; }
  static std::string Fmt(double v, int digits) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.*f", digits, v);
    return b;
  }
};

// Table 3: the methods the paper reports on its xArm, the stand-in that drives both suites, and
// the split (3 seen and 1 unseen of 4 tasks)
const std::vector<std::string> kTable3Methods = {"hide-and-seek", "mahalanobis", "knn",      "pca-kmeans",
                                                 "rnd",           "logpzo",      "safe-lstm", "safe-mlp"};
constexpr const char* kXArmPolicy = "openvla";
const ProtocolConfig kXArmProtocol = {3, 1};

std::string HnsPresetFor(const std::string& suite, const std::string& name) {
  // a learned stand-in takes the paper's settings for the VLA it stands in for
  const std::string policy = policies::StandsFor(name);
  if (policy == "openvla") return "openvla-libero";
  if (policy == "pi0") return "pi0-libero";
  if (policy == "pi05" || suite == "vlabench") return "pi05-vlabench";
  return "default";
}

// what every table says of a dataset: names, success rate, window, the cache key
void Describe(Data& d, const core::DatasetInfo& info) {
  if (d.suite.empty()) d.suite = info.suite;
  if (d.policy.empty()) d.policy = info.policy;
  d.hz = info.control_hz > 0 ? info.control_hz : 20;
  int succ = 0;
  for (auto* e : d.eps) succ += e->success;
  d.success_rate = d.eps.empty() ? 0 : double(succ) / double(d.eps.size());
  if (d.hns_preset.empty()) d.hns_preset = HnsPresetFor(d.suite, d.policy);
  d.window = detector::HnsPreset(d.hns_preset).window;
  d.ctx.dataset_key = DatasetKey(d.eps, d.suite, d.policy);
  d.ctx.window = d.window;
  d.ctx.quiet = true;
}

void LoadData(Data& d, const std::string& cache_root, int jobs, bool quiet) {
  policies::ReplayOptions ro;
  ro.threads = jobs;
  ro.quiet = quiet;
  d.rd = policies::LoadReplay(d.dir, ro);
  d.eps = d.rd.Pointers();
  Describe(d, d.rd.dataset.info);
  d.ctx.cache_dir = (fs::path(cache_root) / d.name).string();
  d.ctx.threads = jobs;
  fs::create_directories(d.ctx.cache_dir);
}

// The engine shift (issue 17): `train`'s episodes followed by `eval`'s as one dataset, with its
// own cache (named `name`, by default after both suites); ShiftSplits gives it its splits.
Data ShiftData(Data& train, Data& eval, const std::string& cache_root, const std::string& name = "") {
  Data x;
  x.suite = train.suite + ">" + eval.suite;
  x.policy = train.policy;
  x.name = name.empty() ? train.suite + "-to-" + eval.suite + "-" + train.policy : name;
  x.dir = train.dir + "|" + eval.dir;
  x.parts = {&train, &eval};
  x.eps = train.eps;
  x.eps.insert(x.eps.end(), eval.eps.begin(), eval.eps.end());
  x.hns_preset = train.hns_preset;
  x.window = train.window;
  x.hz = train.hz;
  x.success_rate = eval.success_rate;
  x.ctx = train.ctx;
  x.ctx.dataset_key = DatasetKey(x.eps, x.suite, x.policy);
  x.ctx.window = x.window;
  x.ctx.cache_dir = (fs::path(cache_root) / x.name).string();
  fs::create_directories(x.ctx.cache_dir);
  return x;
}

// The combined dataset's splits (x = ShiftData(train, eval, ...)): for every seed both have, the
// training and calibration episodes of `train`'s split and the evaluation sets of `eval`'s. The
// two suites list the same tasks in the same order and MakeSplit draws the seen tasks from the
// seed alone, so a method fitted on one engine's rollouts of the seen tasks is scored on the
// other engine's rollouts of the same seen tasks and of the same unseen one.
std::vector<Split> ShiftSplits(const Data& x, const Data& train, const Data& eval) {
  std::vector<Split> out;
  const int offset = int(train.eps.size());
  for (const Split& a : train.splits)
    for (const Split& b : eval.splits) {
      if (a.seed != b.seed) continue;
      if (a.seen_tasks != b.seen_tasks || a.unseen_tasks != b.unseen_tasks)
        throw Error("engine shift " + x.name + ": split seed " + std::to_string(a.seed) + " draws other tasks on " +
                    train.name + " than on " + eval.name + "; the suites must list the same tasks");
      Split c = a;
      c.eval_seen.clear();
      c.eval_unseen.clear();
      for (int i : b.eval_seen) c.eval_seen.push_back(i + offset);
      for (int i : b.eval_unseen) c.eval_unseen.push_back(i + offset);
      out.push_back(c);
    }
  if (out.empty()) throw Error("engine shift " + x.name + ": " + train.name + " and " + eval.name + " share no split seed");
  return out;
}

// ---- methods ---------------------------------------------------------------------------------

std::string DisplayName(const std::string& m) {
  static const std::map<std::string, std::string> names = {
      {"hide-and-seek", "Hide-and-Seek (ours)"},
      {"mahalanobis", "Mahalanobis"},
      {"knn", "k-NN (cosine)"},
      {"pca-kmeans", "PCA-KMeans"},
      {"rnd", "RND"},
      {"logpzo", "LogpZO"},
      {"cluster-entropy", "Cluster Entropy"},
      {"eigenscore", "EigenScore"},
      {"stac", "STAC"},
      {"ace", "ACE"},
      {"safe-mlp", "SAFE-MLP"},
      {"safe-lstm", "SAFE-LSTM"},
      {"max-nll", "Max NLL"},
      {"mean-nll", "Mean NLL"},
      {"max-entropy", "Max Entropy"},
      {"mean-entropy", "Mean Entropy"}};
  auto it = names.find(m);
  return it == names.end() ? m : it->second;
}

std::string FamilyName(const std::string& m) {
  if (m == "hide-and-seek") return "ours";
  if (m == "outside") return "outside (--scores)";
  return baselines::FindMethod(m).family;
}

json HnsJson(const Data& d, int epochs, int warmup,
             const std::function<void(detector::HnsConfig&)>& tweak = nullptr) {
  detector::HnsConfig c = detector::HnsPreset(d.hns_preset);
  c.epochs = epochs;
  c.warmup_epochs = std::min(warmup, epochs);
  if (tweak) tweak(c);
  return detector::ToJson(c);
}

json BaselineConfig(const std::string& name, const Preset& p, json config = nullptr) {
  const auto& m = baselines::FindMethod(name);
  json c = m.defaults;
  if (config.is_object())
    for (auto& [k, v] : config.items()) c[k] = v;
  if (c.contains("epochs") && p.baseline_epoch_scale != 1.0)
    c["epochs"] = std::max(1, int(std::lround(c["epochs"].get<double>() * p.baseline_epoch_scale)));
  return c;
}

// ---- per-variant results over seeds ----------------------------------------------------------

struct VariantResult {
  std::string label, method;
  std::vector<ScoreSet> sets;          // one per seed
  std::vector<SplitResult> results;    // one per seed
  std::string skipped, error;
  int fallbacks = 0;
  MeanSd Stat(const std::function<double(const SplitResult&)>& f) const {
    std::vector<double> v;
    for (const auto& r : results) v.push_back(f(r));
    return Summarize(v);
  }
};

// ---- work items over MPI ranks (bench/cluster.h) ---------------------------------------------

// One RunMethod call the pipeline is about to make.
struct Planned {
  Data* d = nullptr;
  MethodRun run;
  Split split;
  int window = 4;  // the context's window for this call (the window ablation varies it)
};

json SplitToJson(const Split& s) {
  return {{"seed", s.seed},   {"seen_tasks", s.seen_tasks}, {"unseen_tasks", s.unseen_tasks}, {"train", s.train},
          {"calib", s.calib}, {"eval_seen", s.eval_seen},   {"eval_unseen", s.eval_unseen}};
}

Split SplitFromJson(const json& j) {
  Split s;
  s.seed = j.at("seed").get<uint64_t>();
  for (auto [key, v] : std::initializer_list<std::pair<const char*, std::vector<int>*>>{
           {"seen_tasks", &s.seen_tasks}, {"unseen_tasks", &s.unseen_tasks}, {"train", &s.train},
           {"calib", &s.calib}, {"eval_seen", &s.eval_seen}, {"eval_unseen", &s.eval_unseen}})
    *v = j.at(key).get<std::vector<int>>();
  return s;
}

// Expected seconds of a fit: the method's recorded seconds per scored step in this dataset's
// cache (from any earlier entry) times the dataset's steps; without a record, a prior that puts
// Hide-and-Seek (scaled by its epochs) before the baselines.
double ExpectedSeconds(const Planned& p, std::map<std::string, double>& rates) {
  const Data& d = *p.d;
  double steps = 0;
  for (const auto* e : d.eps) steps += double(e->length);
  const std::string key = d.ctx.cache_dir + "|" + p.run.method;
  if (!rates.count(key)) {
    double seconds = 0, scored = 0;
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(d.ctx.cache_dir, ec)) {
      const std::string name = f.path().filename().string();
      if (f.path().extension() != ".json" || name.rfind(p.run.method + "_", 0) != 0) continue;
      try {
        const json j = json::parse(core::ReadFile(f.path().string()));
        seconds += j.at("fit_seconds").get<double>() + j.at("score_seconds").get<double>();
        scored += double(j.at("scored_steps").get<int64_t>());
      } catch (const std::exception&) {
      }
    }
    rates[key] = scored > 0 ? seconds / scored : -1;
  }
  if (rates[key] > 0) return rates[key] * steps;
  if (p.run.method == "hide-and-seek")
    return 1e-4 * steps * (p.run.config.is_object() ? double(p.run.config.value("epochs", 300)) : 300.0);
  return 1e-5 * steps;
}

json FitSpec(const Planned& p, const std::string& entry) {
  const Data& d = *p.d;
  return {{"data", d.dir},
          {"suite", d.suite},
          {"policy", d.policy},
          {"name", d.name},
          {"hns_preset", d.hns_preset},
          {"cache_dir", d.ctx.cache_dir},
          {"dataset_key", d.ctx.dataset_key},
          {"window", p.window},
          {"checkpoint_seconds", d.ctx.checkpoint_seconds},
          {"run", {{"label", p.run.label}, {"method", p.run.method}, {"config", p.run.config}, {"layer", p.run.layer}}},
          {"split", SplitToJson(p.split)},
          {"entry", entry},
          {"parts", [&] {
             json parts = json::array();
             for (const Data* part : d.parts)
               parts.push_back({{"data", part->dir}, {"suite", part->suite}, {"policy", part->policy},
                                {"name", part->name}, {"hns_preset", part->hns_preset}});
             return parts;
           }()}};
}

// Runs one planned fit here; its result lands in the cache. A method that fails inside its fit
// is a result, as in one process: RunMethod records it, nothing is cached, and rank 0's own call
// meets the same error and reports it in the tables. What throws (a dataset a rank cannot read,
// data that differs from rank 0's) fails the item.
void RunPlanned(Data& d, const MethodRun& run, const Split& split, int window) {
  RunContext ctx = d.ctx;
  ctx.window = window;
  RunMethod(run, d.eps, split, ctx);
}

// The datasets a rank other than 0 has loaded for its items, by folder.
std::map<std::string, std::unique_ptr<Data>>& WorkerData() {
  static std::map<std::string, std::unique_ptr<Data>> data;
  return data;
}

struct Runner {
  const Preset& preset;
  int errors = 0;
  bool quiet = false;
  std::string score_root;  // run_dir/scores
  // fit + score seconds of every method run (tuning included), as measured when each was
  // computed: cached runs count their recorded time, so a resumed run reports what the whole
  // run cost, however often it was interrupted (provenance "method_seconds")
  double method_seconds = 0;

  // Under MPI (bench/cluster.h): runs the planned calls that are not finished yet over every
  // rank, so that the Run calls that follow find them in the cache. A no-op in one process.
  void Prefetch(const std::vector<Planned>& plan) {
    if (!cluster::Active()) return;
    std::vector<cluster::Item> items;
    std::map<std::string, const Planned*> local;
    std::map<std::string, double> rates;
    for (const Planned& p : plan) {
      RunContext ctx = p.d->ctx;
      ctx.window = p.window;
      if (Finished(p.run, p.split, p.d->eps, ctx)) continue;
      const std::string entry = CacheEntry(p.run, p.split, p.d->eps, ctx);
      if (entry.empty() || local.count(entry)) continue;
      local[entry] = &p;
      items.push_back({"fit", FitSpec(p, entry),
                       p.d->name + " " + p.run.label + " (" + p.run.method + ", split seed " + std::to_string(p.split.seed) +
                           (p.run.layer >= 0 ? ", layer " + std::to_string(p.run.layer) : "") + ", window " +
                           std::to_string(p.window) + ")",
                       ExpectedSeconds(p, rates)});
    }
    if (items.empty()) return;
    if (!quiet)
      std::fprintf(stderr, "cluster: %zu work items over %d ranks\n", items.size(), cluster::Size());
    cluster::RunItems(items, [&](const cluster::Item& it) {
      const Planned& p = *local.at(it.spec.at("entry").get<std::string>());
      RunPlanned(*p.d, p.run, p.split, p.window);
    });
  }
  void Prefetch(Data& d, const std::vector<MethodRun>& runs, const std::vector<Split>& splits) {
    std::vector<Planned> plan;
    for (const auto& r : runs)
      for (const auto& s : splits) plan.push_back({&d, r, s, d.ctx.window});
    Prefetch(plan);
  }

  VariantResult Run(Data& d, const MethodRun& run, const std::vector<Split>& splits,
                    core::ProgressBar* bar, const EvalOptions& eo = {}, bool export_scores = false) {
    VariantResult v;
    v.label = run.label;
    v.method = run.method;
    for (const Split& s : splits) {
      ScoreSet set = RunMethod(run, d.eps, s, d.ctx);
      method_seconds += set.fit_seconds + set.score_seconds;
      if (bar) bar->Tick();
      if (!set.skipped.empty()) {
        v.skipped = set.skipped;
        break;
      }
      if (!set.error.empty()) {
        v.error = set.error;
        ++errors;
        std::fprintf(stderr, "fdbench: %s on %s (split seed %llu) failed: %s\n", run.label.c_str(),
                     d.name.c_str(), static_cast<unsigned long long>(s.seed), set.error.c_str());
        break;
      }
      SplitResult r = Evaluate(set, d.eps, s, eo);
      v.fallbacks += r.fallbacks;
      if (export_scores) {
        std::string stem = run.method + (run.layer >= 0 ? "_layer" + std::to_string(run.layer) : "");
        ExportScores(set, d.eps, s,
                     (fs::path(score_root) / d.name / ("seed" + std::to_string(s.seed))).string(), stem);
      }
      v.sets.push_back(std::move(set));
      v.results.push_back(r);
    }
    return v;
  }
};

// ---- table helpers ---------------------------------------------------------------------------

const std::vector<std::string> kMetricNames = {"bACC", "wACC", "TWA"};
double MetricOf(const detector::Metrics& m, int k) { return k == 0 ? m.bacc : k == 1 ? m.wacc : m.twa; }

// n "skipped" / "error" cells of a method that did not run, with its reason
std::vector<Cell> NotRun(const VariantResult& v, int n) {
  std::vector<Cell> cells;
  for (int i = 0; i < n; ++i)
    cells.push_back(TextCell(v.skipped.empty() ? "error" : "skipped", v.skipped.empty() ? v.error : v.skipped));
  return cells;
}

std::vector<Cell> MetricCells(const VariantResult& v, bool seen_unseen_full) {
  std::vector<Cell> cells;
  if (!v.skipped.empty() || !v.error.empty()) return NotRun(v, seen_unseen_full ? 6 : 3);
  if (seen_unseen_full) {
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < 3; ++k) {
        const MeanSd s = v.Stat([&](const SplitResult& r) { return MetricOf(pass ? r.unseen : r.seen, k); });
        cells.push_back(NumberCell(s.mean, s.sd, 3));
      }
  } else {  // bACC seen, unseen, and their average
    const MeanSd a = v.Stat([](const SplitResult& r) { return r.seen.bacc; });
    const MeanSd b = v.Stat([](const SplitResult& r) { return r.unseen.bacc; });
    const MeanSd c = v.Stat([](const SplitResult& r) { return 0.5 * (r.seen.bacc + r.unseen.bacc); });
    cells = {NumberCell(a.mean, a.sd, 3), NumberCell(b.mean, b.sd, 3), NumberCell(c.mean, c.sd, 3)};
  }
  return cells;
}

std::vector<Column> FullColumns(const std::vector<const Data*>& ds) {
  std::vector<Column> cols;
  for (const Data* d : ds)
    for (const char* split : {"Seen", "Unseen"})
      for (const auto& m : kMetricNames) cols.push_back({{d->Title(), split, m}});
  return cols;
}

std::vector<Column> BaccColumns(const std::vector<const Data*>& ds) {
  std::vector<Column> cols;
  for (const Data* d : ds)
    for (const char* c : {"bACC seen", "bACC unseen", "bACC avg"}) cols.push_back({{d->Title(), c}});
  return cols;
}

std::string SeedsText(int n) { return std::to_string(n) + (n == 1 ? " split seed" : " split seeds"); }

std::string Caption(const Preset& p, const std::vector<const Data*>& ds, int seeds, int epochs,
                    const std::string& extra = "") {
  std::ostringstream o;
  o << "Preset " << p.name << "; " << SeedsText(seeds) << " (mean ± sd); ";
  for (size_t i = 0; i < ds.size(); ++i)
    o << (i ? ", " : "") << ds[i]->name << ": " << ds[i]->eps.size() << " episodes, window "
      << ds[i]->window;
  o << "; Hide-and-Seek " << epochs << " epochs; metrics averaged over alpha in {0.15, 0.20, 0.25}"
    << " with the functional conformal band. " << extra;
  return o.str();
}

void AddFallbackNote(Table& t, int fallbacks) {
  if (fallbacks > 0)
    t.notes.push_back(std::to_string(fallbacks) +
                      " (split, alpha) band(s) had too few calibration successes for the conformal "
                      "rank at that alpha; their threshold is the largest calibration score, without "
                      "the conformal guarantee. More episodes per task remove this.");
}

void AddMethodNotes(Table& t, const std::vector<VariantResult>& vs) {
  std::set<std::string> seen;
  for (const auto& v : vs) {
    std::string n;
    if (!v.skipped.empty()) n = v.label + ": skipped, " + v.skipped;
    if (!v.error.empty()) n = v.label + ": error, " + v.error;
    if (!n.empty() && seen.insert(n).second) t.notes.push_back(n);
  }
}

// ---- figures ---------------------------------------------------------------------------------

const std::vector<std::string> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                           "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                                           "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
                                           "#3182bd"};

double MeanOnsetFraction(const Data& d, const std::vector<int>& idx) {
  double sum = 0;
  int n = 0;
  for (int i : idx) {
    const auto* e = d.eps[size_t(i)];
    if (!e->success && e->onset_step && e->length > 0) sum += double(*e->onset_step) / e->length, ++n;
  }
  return n ? sum / n : kNaN;
}

// Why balanced accuracy is undefined on the episodes `idx` (a figure's note): one class only.
std::string UndefinedBaccWhy(const Data& d, const std::vector<int>& idx) {
  size_t failures = 0;
  for (int i : idx) failures += !d.eps[size_t(i)]->success;
  if (idx.empty()) return "split seed 0 has no such episodes";
  const std::string n = std::to_string(idx.size());
  if (failures == idx.size()) return "split seed 0's " + n + " episodes there are all failures";
  if (failures == 0) return "split seed 0's " + n + " episodes there are all successes";
  return "the methods' scores there are undefined";
}

// Curves resampled on a normalised time axis: bin b holds s at window floor(b / bins * N).
void Dynamics(const ScoreSet& s, const Data& d, const std::vector<int>& idx, bool failures, int bins,
              std::vector<double>& mean, std::vector<double>& lo, std::vector<double>& hi) {
  mean.assign(size_t(bins), 0);
  std::vector<double> sq(size_t(bins), 0);
  int n = 0;
  for (int i : idx) {
    if (d.eps[size_t(i)]->success == failures) continue;
    const auto& c = s.curves[size_t(i)];
    for (int b = 0; b < bins; ++b) {
      const double v = c[std::min(c.size() - 1, size_t(double(b) / bins * double(c.size())))];
      mean[size_t(b)] += v;
      sq[size_t(b)] += v * v;
    }
    ++n;
  }
  lo.assign(size_t(bins), kNaN);
  hi.assign(size_t(bins), kNaN);
  if (!n) {
    mean.assign(size_t(bins), kNaN);
    return;
  }
  for (int b = 0; b < bins; ++b) {
    mean[size_t(b)] /= n;
    const double var = std::max(0.0, sq[size_t(b)] / n - mean[size_t(b)] * mean[size_t(b)]);
    lo[size_t(b)] = mean[size_t(b)] - std::sqrt(var);
    hi[size_t(b)] = mean[size_t(b)] + std::sqrt(var);
  }
}

Series Ser(const std::string& label, std::vector<double> x, std::vector<double> y, const std::string& color,
           bool dashed = false) {
  Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = color;
  s.dashed = dashed;
  return s;
}

// A figure that fails is an error in the summary, never an abort of the run.
struct FigureSink {
  std::string dir;
  int written = 0, errors = 0;
  std::vector<std::pair<std::string, std::string>> list;  // (relative path, caption)
  void Try(const std::string& file, const std::string& caption, const std::function<void(const std::string&)>& draw) {
    const std::string path = (fs::path(dir) / file).string();
    try {
      draw(path);
      ++written;
      list.push_back({"figures/" + file, caption});
    } catch (const std::exception& e) {
      ++errors;
      std::fprintf(stderr, "fdbench: figure %s failed: %s\n", file.c_str(), e.what());
    }
  }
};

// ---- the main tables -------------------------------------------------------------------------

struct MainResult {
  std::map<std::string, std::vector<VariantResult>> by_data;  // data name -> rows
};

std::vector<MethodRun> MainMethods(const Data& d, const Preset& p, const std::map<std::string, json>& tuned,
                                   const std::vector<std::string>& only = {}) {
  std::vector<MethodRun> runs;
  auto wanted = [&](const std::string& m) { return only.empty() || std::find(only.begin(), only.end(), m) != only.end(); };
  if (wanted("hide-and-seek")) runs.push_back({DisplayName("hide-and-seek"), "hide-and-seek", HnsJson(d, p.epochs, p.warmup), -1});
  for (const auto& m : baselines::Methods()) {
    if (!wanted(m.name)) continue;
    auto it = tuned.find(m.name);
    runs.push_back({DisplayName(m.name), m.name, BaselineConfig(m.name, p, it == tuned.end() ? json(nullptr) : it->second), -1});
  }
  for (const auto& m : only)
    if (m != "hide-and-seek") baselines::FindMethod(m);  // unknown names are errors
  return runs;
}

// Picks each baseline's config from its search space on seen tasks only: fit on 80 % of the
// first split's training episodes, threshold on its calibration successes, score bACC on the
// held-out 20 % of training episodes.
std::map<std::string, json> TuneBaselines(Data& d, const Preset& p, Runner& runner, std::vector<std::string>& log,
                                          const std::vector<std::string>& only) {
  std::map<std::string, json> chosen;
  if (!p.tune) return chosen;
  auto wanted = [&](const std::string& m) { return only.empty() || std::find(only.begin(), only.end(), m) != only.end(); };
  Split inner = d.splits.front();
  std::map<int, std::vector<int>> by_task;
  for (int i : inner.train) by_task[d.eps[size_t(i)]->task].push_back(i);
  inner.train.clear();
  inner.eval_seen.clear();
  for (auto& [t, idx] : by_task) {
    const int hold = std::max(1, int(std::lround(0.2 * double(idx.size()))));
    for (size_t k = 0; k < idx.size(); ++k) (int(k) < int(idx.size()) - hold ? inner.train : inner.eval_seen).push_back(idx[k]);
  }
  inner.eval_unseen = inner.eval_seen;  // unused by the criterion
  {  // under MPI: the whole grid over the ranks first
    std::vector<Planned> plan;
    for (const auto& m : baselines::Methods())
      if (wanted(m.name) && baselines::NotApplicableReason(m, *d.eps.front()).empty())
        for (const auto& cfg : m.search_space)
          plan.push_back({&d, {DisplayName(m.name), m.name, BaselineConfig(m.name, p, cfg), -1}, inner, d.ctx.window});
    runner.Prefetch(plan);
  }
  size_t total = 0;
  for (const auto& m : baselines::Methods()) total += wanted(m.name) ? m.search_space.size() : 0;
  core::ProgressBar bar("tune " + d.name, total, runner.quiet);
  for (const auto& m : baselines::Methods()) {
    if (!wanted(m.name)) continue;
    if (!baselines::NotApplicableReason(m, *d.eps.front()).empty() || m.search_space.empty()) {
      bar.Tick(m.search_space.size());
      continue;
    }
    double best = -1;
    json best_cfg;
    for (const auto& cfg : m.search_space) {
      MethodRun run{DisplayName(m.name), m.name, BaselineConfig(m.name, p, cfg), -1};
      ScoreSet s = RunMethod(run, d.eps, inner, d.ctx);
      runner.method_seconds += s.fit_seconds + s.score_seconds;
      bar.Tick();
      if (!s.ok()) continue;
      const double bacc = Evaluate(s, d.eps, inner).seen.bacc;
      if (std::isfinite(bacc) && bacc > best) best = bacc, best_cfg = cfg;
    }
    if (best >= 0) {
      chosen[m.name] = best_cfg;
      log.push_back(d.name + " " + m.name + ": " + best_cfg.dump() + " (inner bACC " + Data::Fmt(best, 3) + ")");
    }
  }
  return chosen;
}

// The main tables' JSON extras of one method on one dataset (Table::extra): beside the paper's
// columns, each split's other rates and the field's metrics (detector/field_metrics.h), mean and
// sd over the split seeds; null when the method did not run.
json FieldExtra(const VariantResult& v) {
  if (v.results.empty()) return nullptr;
  auto stat = [&](const std::function<double(const SplitResult&)>& f) {
    const MeanSd m = v.Stat(f);
    return json{{"mean", std::isfinite(m.mean) ? json(m.mean) : json(nullptr)},
                {"sd", std::isfinite(m.sd) ? json(m.sd) : json(nullptr)}};
  };
  json out;
  for (int pass = 0; pass < 2; ++pass) {
    auto M = [pass](const SplitResult& r) -> const detector::Metrics& { return pass ? r.unseen : r.seen; };
    auto F = [pass](const SplitResult& r) -> const FieldResult& { return pass ? r.unseen_field : r.seen_field; };
    json j = {{"tpr", stat([&](const SplitResult& r) { return M(r).tpr; })},
              {"tnr", stat([&](const SplitResult& r) { return M(r).tnr; })},
              {"detection_time", stat([&](const SplitResult& r) { return M(r).detection_time; })},
              {"detection_time_all", stat([&](const SplitResult& r) { return M(r).detection_time_all; })},
              {"lag_windows", stat([&](const SplitResult& r) { return M(r).lag; })},
              {"auroc", stat([&](const SplitResult& r) { return F(r).threshold_free.auroc; })},
              {"pr_auc", stat([&](const SplitResult& r) { return F(r).threshold_free.pr_auc; })},
              {"false_alarm_time", stat([&](const SplitResult& r) { return F(r).false_alarms.mean; })}};
    for (size_t h = 0; h < detector::kHorizons.size(); ++h)
      j["horizon_auroc"][std::to_string(int(std::lround(100 * detector::kHorizons[h])))] =
          stat([&](const SplitResult& r) { return F(r).threshold_free.horizon_auroc[h]; });
    for (const auto& named : {std::pair{"tpr_ci", &FieldResult::tpr_ci}, std::pair{"tnr_ci", &FieldResult::tnr_ci},
                              std::pair{"bacc_ci", &FieldResult::bacc_ci}}) {
      const auto ci = named.second;  // not a structured binding: lambdas capture it (clang 14)
      j[named.first] = {{"low", stat([&](const SplitResult& r) { return (F(r).*ci).low; })},
                        {"high", stat([&](const SplitResult& r) { return (F(r).*ci).high; })}};
    }
    out[pass ? "unseen" : "seen"] = std::move(j);
  }
  return out;
}

Table MainTable(const std::string& id, const std::string& title, const std::vector<Data*>& ds,
                const std::map<std::string, std::vector<VariantResult>>& rows, const Preset& p,
                const std::vector<std::string>& tuning = {}) {
  Table t;
  t.id = id;
  t.title = title;
  std::vector<const Data*> cds(ds.begin(), ds.end());
  t.caption = Caption(p, cds, p.seeds, p.epochs, p.tune ? "Baselines tuned on seen tasks (train / held-out train)." : "Baselines at their default configs (no tuning in this preset).");
  t.columns = {{{"", "", "Method"}}, {{"", "", "Family"}}};
  for (auto& c : FullColumns(cds)) t.columns.push_back(c);
  const auto& first = rows.at(ds.front()->name);
  int fallbacks = 0;
  t.extra = json::array();
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label), TextCell(FamilyName(first[r].method))};
    json extra = {{"method", first[r].label}};
    for (const Data* d : ds) {
      const auto& v = rows.at(d->name)[r];
      for (auto& c : MetricCells(v, true)) row.push_back(c);
      fallbacks += v.fallbacks;
      extra[d->name] = FieldExtra(v);
    }
    t.rows.push_back(row);
    t.extra.push_back(std::move(extra));
  }
  for (const Data* d : ds) AddMethodNotes(t, rows.at(d->name));
  AddFallbackNote(t, fallbacks);
  for (const auto& line : tuning)
    for (const Data* d : ds)
      if (line.rfind(d->name + " ", 0) == 0) t.notes.push_back("tuned: " + line);
  return t;
}

// The engine shift (issue 17): each Table 3 method fitted on the CUBE rollouts of one engine and
// evaluated on that engine's and on the other's (`b2m`, `m2b`: ShiftData), bACC seen and unseen.
Table EngineShiftTable(const Data& bullet, const Data& mujoco, const Data& b2m, const Data& m2b,
                       const std::map<std::string, std::vector<VariantResult>>& rows, const Preset& p) {
  Table t;
  t.id = "engine_shift";
  t.title = "Engine shift: CUBE detectors trained on one engine's rollouts, evaluated on both";
  t.caption = Caption(p, {&bullet, &mujoco}, p.seeds, p.epochs,
                      "Seen: the band from the training engine's calibration successes, evaluated on the other "
                      "engine's rollouts of the same seen tasks; unseen: the protocol's band from the evaluated "
                      "rollouts' eval-seen successes, on the unseen task.");
  const struct {
    const Data* d;
    const char* train;
    const char* eval;
  } cross[] = {{&bullet, "Bullet (xArm)", "Bullet"},
               {&b2m, "Bullet (xArm)", "MuJoCo"},
               {&mujoco, "MuJoCo (Panda)", "MuJoCo"},
               {&m2b, "MuJoCo (Panda)", "Bullet"}};
  t.columns = {{{"", "", "Method"}}, {{"", "", "Family"}}};
  for (const auto& c : cross)
    for (const char* m : {"bACC seen", "bACC unseen"})
      t.columns.push_back({{std::string("trained on ") + c.train, std::string("evaluated on ") + c.eval, m}});
  const auto& first = rows.at(bullet.name);
  int fallbacks = 0;
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label), TextCell(FamilyName(first[r].method))};
    for (const auto& c : cross) {
      const VariantResult& v = rows.at(c.d->name).at(r);
      std::vector<Cell> cells = MetricCells(v, false);  // seen, unseen, average
      row.insert(row.end(), cells.begin(), cells.begin() + 2);
      fallbacks += v.fallbacks;
    }
    t.rows.push_back(row);
  }
  for (const auto& c : cross) AddMethodNotes(t, rows.at(c.d->name));
  AddFallbackNote(t, fallbacks);
  t.notes.push_back("The same four CUBE task specs on two engines: Bullet's xArm 6 (suite cube, success " +
                    Data::Fmt(100 * bullet.success_rate, 1) + " %) and MuJoCo's Panda standing where the xArm stands "
                    "(suite cube-mujoco, success " + Data::Fmt(100 * mujoco.success_rate, 1) +
                    " %), both driven by the " + bullet.policy + " stand-in. What shifts is the engine, the arm and its "
                    "controller together: the contacts, the grasps and the failures they cause, and the embeddings' "
                    "trajectories; the world coordinates, tasks, instructions and the policy's embedding network are the "
                    "same.");
  for (const Data* d : {&bullet, &mujoco}) {  // the failures each engine's physics produced
    std::map<std::string, int> types;
    for (const core::Episode* e : d->eps)
      if (!e->success) ++types[core::FailureTypeName(e->failure_type)];
    std::string line = d->name + " failures by type:";
    for (const auto& [type, n] : types) line += " " + type + " " + std::to_string(n) + ",";
    line.back() = '.';
    t.notes.push_back(line);
  }
  return t;
}

// The field's extra metrics (issue 19; detector/field_metrics.h) for every main method: the
// threshold-free AUROC and PR-AUC of each episode's maximum score, and the 95 % bootstrap
// interval of bACC (bounds averaged over the split seeds), seen and unseen.
Cell IntervalCell(const MeanSd& lo, const MeanSd& hi) {
  if (!std::isfinite(lo.mean) || !std::isfinite(hi.mean)) return TextCell("–");
  char b[64];
  std::snprintf(b, sizeof(b), "[%.3f, %.3f]", lo.mean, hi.mean);
  return TextCell(b, "95 % interval, its bounds averaged over the split seeds");
}

Table FieldTable(const std::vector<Data*>& ds, const std::map<std::string, std::vector<VariantResult>>& rows,
                 const Preset& p) {
  Table t;
  t.id = "field_metrics";
  t.title = "Metrics the field also reports: ROC-AUC, PR-AUC and bACC intervals";
  std::vector<const Data*> cds(ds.begin(), ds.end());
  t.caption = Caption(p, cds, p.seeds, p.epochs,
                      "AUROC and PR-AUC of each episode's maximum score (failures positive; no threshold); bACC "
                      "[95 % bootstrap interval over episodes, resampled within each class, the bands fixed], "
                      "as in Tables 1 and 2 averaged over alpha 0.15-0.25. Same detectors as the main tables.");
  t.columns = {{{"", "Method"}}};
  for (const Data* d : cds)
    for (const char* c : {"AUROC seen", "AUROC unseen", "PR-AUC seen", "PR-AUC unseen", "bACC seen CI", "bACC unseen CI"})
      t.columns.push_back({{d->Title(), c}});
  const auto& first = rows.at(ds.front()->name);
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label)};
    for (const Data* d : ds) {
      const VariantResult& v = rows.at(d->name)[r];
      if (v.results.empty()) {
        for (auto& c : NotRun(v, 6)) row.push_back(c);
        continue;
      }
      for (int pass = 0; pass < 2; ++pass) {
        const MeanSd a = v.Stat([&](const SplitResult& x) { return (pass ? x.unseen_field : x.seen_field).threshold_free.auroc; });
        row.push_back(NumberCell(a.mean, a.sd, 3));
      }
      for (int pass = 0; pass < 2; ++pass) {
        const MeanSd a = v.Stat([&](const SplitResult& x) { return (pass ? x.unseen_field : x.seen_field).threshold_free.pr_auc; });
        row.push_back(NumberCell(a.mean, a.sd, 3));
      }
      for (int pass = 0; pass < 2; ++pass) {
        const MeanSd lo = v.Stat([&](const SplitResult& x) { return (pass ? x.unseen_field : x.seen_field).bacc_ci.low; });
        const MeanSd hi = v.Stat([&](const SplitResult& x) { return (pass ? x.unseen_field : x.seen_field).bacc_ci.high; });
        row.push_back(IntervalCell(lo, hi));
      }
    }
    t.rows.push_back(row);
  }
  return t;
}

// Wilson 95 % intervals of TPR and TNR (issue 19): over each evaluation set's failures and
// successes, of the alpha-averaged rates; bounds averaged over the split seeds.
Table RateIntervalTable(const std::vector<Data*>& ds, const std::map<std::string, std::vector<VariantResult>>& rows,
                        const Preset& p) {
  Table t;
  t.id = "rate_intervals";
  t.title = "TPR and TNR with Wilson 95 % intervals";
  std::vector<const Data*> cds(ds.begin(), ds.end());
  t.caption = Caption(p, cds, p.seeds, p.epochs,
                      "Wilson score intervals of the alpha-averaged TPR (over the set's failures) and TNR (over its "
                      "successes), their bounds averaged over the split seeds. Same detectors as the main tables.");
  t.columns = {{{"", "Method"}}};
  for (const Data* d : cds)
    for (const char* c : {"TPR seen", "TNR seen", "TPR unseen", "TNR unseen"}) t.columns.push_back({{d->Title(), c}});
  const auto& first = rows.at(ds.front()->name);
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label)};
    for (const Data* d : ds) {
      const VariantResult& v = rows.at(d->name)[r];
      if (v.results.empty()) {
        for (auto& c : NotRun(v, 4)) row.push_back(c);
        continue;
      }
      for (int pass = 0; pass < 2; ++pass)
        for (int rate = 0; rate < 2; ++rate) {
          auto ci = [&](const SplitResult& x) { const FieldResult& f = pass ? x.unseen_field : x.seen_field; return rate ? f.tnr_ci : f.tpr_ci; };
          const MeanSd m = v.Stat([&](const SplitResult& x) { const detector::Metrics& mm = pass ? x.unseen : x.seen; return rate ? mm.tnr : mm.tpr; });
          const MeanSd lo = v.Stat([&](const SplitResult& x) { return ci(x).low; });
          const MeanSd hi = v.Stat([&](const SplitResult& x) { return ci(x).high; });
          Cell c = IntervalCell(lo, hi);
          if (std::isfinite(m.mean)) {
            char b[96];
            std::snprintf(b, sizeof(b), "%.3f %s", m.mean, c.text.c_str());
            c.text = b;
            c.mean = m.mean;
            c.sd = m.sd;
          }
          row.push_back(c);
        }
    }
    t.rows.push_back(row);
  }
  return t;
}

// Horizon AUROC (FIPER-style: the score maximum over the first 25 / 50 / 75 / 100 % of each
// episode) and when false alarms fire on successes, unseen tasks.
Table HorizonTable(const std::vector<Data*>& ds, const std::map<std::string, std::vector<VariantResult>>& rows,
                   const Preset& p) {
  Table t;
  t.id = "horizon_auroc";
  t.title = "Horizon AUROC and false-alarm timing (unseen tasks)";
  std::vector<const Data*> cds(ds.begin(), ds.end());
  t.caption = Caption(p, cds, p.seeds, p.epochs,
                      "AUROC of the score maximum over the first 25, 50, 75 and 100 % of each episode's windows; "
                      "false alarms: first alarm / episode windows on the successes that alarm, pooled over alpha "
                      "0.15-0.25 (mean ± sd over split seeds of the pooled mean). Eval-unseen episodes.");
  t.columns = {{{"", "Method"}}};
  for (const Data* d : cds)
    for (const char* c : {"AUROC@25%", "AUROC@50%", "AUROC@75%", "AUROC@100%", "False alarm time"})
      t.columns.push_back({{d->Title(), c}});
  const auto& first = rows.at(ds.front()->name);
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label)};
    for (const Data* d : ds) {
      const VariantResult& v = rows.at(d->name)[r];
      if (v.results.empty()) {
        for (auto& c : NotRun(v, 5)) row.push_back(c);
        continue;
      }
      for (size_t h = 0; h < detector::kHorizons.size(); ++h) {
        const MeanSd a = v.Stat([&](const SplitResult& x) { return x.unseen_field.threshold_free.horizon_auroc[h]; });
        row.push_back(NumberCell(a.mean, a.sd, 3));
      }
      const MeanSd fa = v.Stat([](const SplitResult& x) { return x.unseen_field.false_alarms.mean; });
      row.push_back(NumberCell(fa.mean, fa.sd, 3));
    }
    t.rows.push_back(row);
  }
  return t;
}

// Detection patience k (issue 19): an alarm only after k consecutive exceedances; bACC averaged
// over seen and unseen, the same fitted detectors and bands as the main tables.
Table PatienceTable(const std::vector<Data*>& ds, const std::map<std::string, std::vector<VariantResult>>& rows,
                    const Preset& p) {
  const std::vector<int> ks = {1, 2, 3};
  Table t;
  t.id = "ablation_patience";
  t.title = "Ablation: detection patience (k consecutive exceedances before an alarm)";
  std::vector<const Data*> cds(ds.begin(), ds.end());
  t.caption = Caption(p, cds, p.seeds, p.epochs,
                      "bACC averaged over seen and unseen tasks; k = 1 is the paper's rule (Tables 1 and 2). "
                      "Same fitted detectors and bands; only the alarm rule differs.");
  t.columns = {{{"", "Method"}}};
  for (const Data* d : cds)
    for (int k : ks) t.columns.push_back({{d->Title(), "k = " + std::to_string(k)}});
  const auto& first = rows.at(ds.front()->name);
  for (size_t r = 0; r < first.size(); ++r) {
    std::vector<Cell> row = {TextCell(first[r].label)};
    for (Data* d : ds) {
      const VariantResult& v = rows.at(d->name)[r];
      if (v.sets.empty()) {
        for (auto& c : NotRun(v, int(ks.size()))) row.push_back(c);
        continue;
      }
      for (int k : ks) {
        EvalOptions eo;
        eo.patience = k;
        eo.field_metrics = false;
        std::vector<double> b;
        for (size_t i = 0; i < v.sets.size(); ++i) {
          const SplitResult x = Evaluate(v.sets[i], d->eps, d->splits[i], eo);
          b.push_back(0.5 * (x.seen.bacc + x.unseen.bacc));
        }
        const MeanSd m = Summarize(b);
        row.push_back(NumberCell(m.mean, m.sd, 3));
      }
    }
    t.rows.push_back(row);
  }
  return t;
}

// ---- the whole pipeline ----------------------------------------------------------------------

struct Pipeline {
  const Preset& p;
  std::string run_dir, results_dir;
  int jobs = 1;
  bool quiet = false;
  Runner runner;
  std::vector<Table> tables;
  FigureSink figures;
  std::vector<std::string> tuning_log;
  std::vector<std::pair<std::string, std::string>> videos;  // (video, curve figure) relative to results
  std::vector<std::string> video_captions;

  Pipeline(const Preset& preset, std::string run, std::string results, int j, bool q)
      : p(preset), run_dir(std::move(run)), results_dir(std::move(results)), jobs(j), quiet(q), runner{preset, 0, q, "", 0.0} {
    runner.quiet = q;
    runner.score_root = (fs::path(run_dir) / "scores").string();
    figures.dir = (fs::path(results_dir) / "figures").string();
  }

  // The dataset's splits for seeds 0..n-1. `dropped`: a seed whose split cannot be made (a
  // small preset's training share without a failure) is left out and said there, unless no
  // seed is left; null: any such seed stops the run, naming the dataset.
  std::vector<Split> Splits(const Data& d, int n, const ProtocolConfig& pc, std::vector<std::string>* dropped = nullptr) const {
    std::vector<Split> out;
    std::string first;
    for (uint64_t s : SplitSeeds(n)) {
      try {
        out.push_back(MakeSplit(d.eps, pc, s));
      } catch (const Error& e) {
        const std::string why = "dataset " + d.name + " (" + d.dir + "): " + e.what();
        if (!dropped) throw Error(why);
        if (first.empty()) first = why;
        dropped->push_back(d.name + ": split seed " + std::to_string(s) + " left out (" + e.what() + ")");
      }
    }
    if (out.empty()) throw Error(first + "; no split seed of " + std::to_string(n) + " can be made");
    return out;
  }

  std::map<std::string, std::vector<VariantResult>> RunMain(std::vector<Data*>& ds,
                                                            const std::vector<std::string>& only = {}) {
    std::map<std::string, std::vector<VariantResult>> rows;
    std::vector<std::vector<MethodRun>> runs;
    std::vector<Planned> plan;
    for (Data* d : ds) {
      // an engine-shift dataset runs each method as configured on the dataset it is fitted on
      // (whose own table logs that tuning)
      Data& fitted_on = d->parts.empty() ? *d : *d->parts.front();
      std::vector<std::string> again;
      const auto tuned = TuneBaselines(fitted_on, p, runner, d->parts.empty() ? tuning_log : again, only);
      runs.push_back(MainMethods(fitted_on, p, tuned, only));
      for (const auto& r : runs.back())
        for (const auto& s : d->splits) plan.push_back({d, r, s, d->ctx.window});
    }
    runner.Prefetch(plan);  // under MPI: every dataset's fits over the ranks at once
    for (size_t k = 0; k < ds.size(); ++k) {
      Data* d = ds[k];
      core::ProgressBar bar("methods " + d->name, runs[k].size() * d->splits.size(), quiet);
      for (const auto& r : runs[k]) rows[d->name].push_back(runner.Run(*d, r, d->splits, &bar, {}, true));
    }
    return rows;
  }

  // An ablation table over variants of Hide-and-Seek (bACC seen / unseen / average).
  Table Ablation(const std::string& id, const std::string& title, const std::vector<Data*>& ds,
                 const std::vector<std::string>& labels,
                 const std::function<json(const Data&, size_t)>& config_of,
                 std::map<std::string, std::vector<VariantResult>>* keep = nullptr, const std::string& extra = "") {
    Table t;
    t.id = id;
    t.title = title;
    std::vector<const Data*> cds(ds.begin(), ds.end());
    t.caption = Caption(p, cds, p.ablation_seeds, p.ablation_epochs, extra);
    t.columns = {{{"", "Variant"}}};
    for (auto& c : BaccColumns(cds)) t.columns.push_back(c);
    std::vector<std::vector<VariantResult>> per(ds.size());
    {
      std::vector<Planned> plan;
      for (Data* d : ds)
        for (const Split& s : Splits(*d, p.ablation_seeds, {}))
          for (size_t i = 0; i < labels.size(); ++i) plan.push_back({d, {labels[i], "hide-and-seek", config_of(*d, i), -1}, s, d->ctx.window});
      runner.Prefetch(plan);
    }
    for (size_t k = 0; k < ds.size(); ++k) {
      Data& d = *ds[k];
      const auto splits = Splits(d, p.ablation_seeds, {});
      core::ProgressBar bar(id + " " + d.name, labels.size() * splits.size(), quiet);
      for (size_t i = 0; i < labels.size(); ++i)
        per[k].push_back(runner.Run(d, {labels[i], "hide-and-seek", config_of(d, i), -1}, splits, &bar));
    }
    int fallbacks = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      std::vector<Cell> row = {TextCell(labels[i])};
      for (size_t k = 0; k < ds.size(); ++k) {
        for (auto& c : MetricCells(per[k][i], false)) row.push_back(c);
        fallbacks += per[k][i].fallbacks;
      }
      t.rows.push_back(row);
    }
    for (auto& v : per) AddMethodNotes(t, v);
    AddFallbackNote(t, fallbacks);
    if (keep)
      for (size_t k = 0; k < ds.size(); ++k) (*keep)[ds[k]->name] = per[k];
    return t;
  }

  void Publish(const Table& t) {
    ValidateTable(t);
    WriteTable(t, (fs::path(results_dir) / "tables").string());
    tables.push_back(t);
  }
};

Data MakeData(const std::string& suite, const std::string& policy, const std::string& run_dir) {
  Data d;
  d.suite = suite;
  d.policy = policy;
  d.name = suite + "-" + policy;
  d.dir = (fs::path(run_dir) / "data" / d.name).string();
  return d;
}

void CollectData(const Data& d, const Preset& p, int jobs, bool quiet, uint64_t seed, int episodes_per_task) {
  CollectConfig c;
  c.suite = d.suite;
  c.policy = d.policy;
  c.episodes_per_task = episodes_per_task;
  c.seed = seed;
  c.video_per_task = p.videos_per_task;
  c.video_tasks = p.video_tasks;
  c.jobs = jobs;
  c.layers = d.policy == "openvla" || d.policy == "openvla-bc";
  c.embed_dim = policies::IsLearnedPolicy(d.policy) ? 0 : p.embed_dim;  // learned: their width
  c.out = d.dir;
  c.quiet = quiet;
  const CollectSummary s = CollectOverRanks(c);  // under MPI: as shards over the ranks
  if (!quiet)
    std::fprintf(stderr, "collect %s: %d episodes (%d new) in %.1f s\n", d.name.c_str(), s.episodes,
                 s.collected, s.seconds);
}

// The per-step cost of each method, measured in this run, plus the Monitor's streaming step.
Table LatencyTable(const std::vector<Data*>& ds, const std::map<std::string, std::vector<VariantResult>>& rows) {
  Table t;
  t.id = "latency";
  t.title = "Latency: per-step cost of each failure detector";
  const Data& d = *ds.front();
  t.caption = "Measured on " + d.name + " in this run (split seed 0, one thread per fit unless --jobs). "
              "Batch: scoring each whole episode in one call, per environment step. Streaming: the "
              "runtime Monitor, one call per step. Multi-sampling methods also need N = 10 policy "
              "samples per step, a cost of the policy (a 7B VLA forward pass on a GPU), not of the "
              "scorer; it is listed, not measured, since the stand-ins are not VLAs.";
  t.columns = {{{"Method"}}, {{"Family"}}, {{"Scorer, batch (ms / step)"}}, {{"Streaming (ms / step)"}},
               {{"Fit (s)"}}, {{"Extra policy calls / step"}}};
  for (const auto& v : rows.at(d.name)) {
    std::vector<Cell> row = {TextCell(v.label), TextCell(FamilyName(v.method))};
    if (v.sets.empty()) {
      const std::string why = v.skipped.empty() ? v.error : v.skipped;
      row.push_back(TextCell(v.skipped.empty() ? "error" : "skipped", why));
      row.push_back(TextCell("–"));
      row.push_back(TextCell("–"));
    } else {
      const ScoreSet& s = v.sets.front();
      row.push_back(NumberCell(1e3 * s.score_seconds / double(std::max<int64_t>(1, s.scored_steps)), kNaN, 4));
      Cell streaming = TextCell("–");
      if (v.method == "hide-and-seek" && !s.model_path.empty()) {
        auto loaded = detector::HideAndSeek::Load(s.model_path);
        detector::Monitor mon(*loaded.detector, detector::FixedBand(0.5f));
        int64_t steps = 0;
        const auto t0 = std::chrono::steady_clock::now();
        for (size_t i = 0; i < std::min<size_t>(d.eps.size(), 40); ++i) {
          const auto& e = *d.eps[i];
          mon.Reset();
          for (int64_t k = 0; k < e.embeddings.rows(); ++k, ++steps)
            mon.Step(std::span<const float>(e.embeddings.data() + k * e.embeddings.cols(), size_t(e.embeddings.cols())));
        }
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        streaming = NumberCell(1e3 * sec / double(std::max<int64_t>(1, steps)), kNaN, 4);
      }
      row.push_back(streaming);
      row.push_back(NumberCell(s.fit_seconds, kNaN, 1));
    }
    const bool ms = v.method != "hide-and-seek" && baselines::FindMethod(v.method).multi_sampling;
    row.push_back(TextCell(ms ? "10" : "0"));
    t.rows.push_back(row);
  }
  t.rows.push_back({TextCell("VLM monitor (Qwen3-VL-8B)"), TextCell("vlm"),
                    TextCell("not reproducible offline", "the paper reports 2.343 s per step on an NVIDIA A6000"),
                    TextCell("–"), TextCell("–"), TextCell("–")});
  t.notes.push_back("VLM row: not run here (no VLM offline); the paper measures 2.343 s per step vs 0.001 s for Hide-and-Seek on a GPU.");
  return t;
}

Table StatsTable(const std::vector<Data*>& ds) {
  Table t;
  t.id = "benchmark_stats";
  t.title = "Benchmark statistics: tasks and rollouts per split";
  t.caption = "Split seed 0 (each seed draws its own seen / unseen tasks; counts per split are the same for every seed when tasks have equal episode counts). Failures in parentheses.";
  t.columns = {{{"Dataset"}}, {{"Tasks"}}, {{"Episodes"}}, {{"Success rate"}}, {{"Mean length"}},
               {{"Failures with onset"}}, {{"Train"}}, {{"Calibration"}}, {{"Eval seen"}}, {{"Eval unseen"}}};
  for (const Data* d : ds) {
    std::set<int> tasks;
    double len = 0;
    int with_onset = 0, fails = 0;
    for (auto* e : d->eps) {
      tasks.insert(e->task);
      len += e->length;
      fails += !e->success;
      with_onset += !e->success && e->onset_step.has_value();
    }
    const Split& s = d->splits.front();
    auto count = [&](const std::vector<int>& idx) {
      int f = 0;
      for (int i : idx) f += !d->eps[size_t(i)]->success;
      return TextCell(std::to_string(idx.size()) + " (" + std::to_string(f) + ")");
    };
    t.rows.push_back({TextCell(d->name), TextCell(std::to_string(tasks.size())), TextCell(std::to_string(d->eps.size())),
                      NumberCell(100 * d->success_rate, kNaN, 1), NumberCell(len / std::max<size_t>(1, d->eps.size()), kNaN, 1),
                      TextCell(std::to_string(with_onset) + " / " + std::to_string(fails)), count(s.train), count(s.calib),
                      count(s.eval_seen), count(s.eval_unseen)});
  }
  return t;
}

// Per-task success rates of each dataset (the stand-ins' calibration, for the README).
Table SuccessTable(const std::vector<Data*>& ds) {
  Table t;
  t.id = "success_rates";
  t.title = "Stand-in success rates per task";
  t.caption = "Share of successful episodes per task in the datasets this run collected.";
  t.columns = {{{"Dataset"}}};
  int max_task = 0;
  for (const Data* d : ds)
    for (auto* e : d->eps) max_task = std::max(max_task, e->task);
  for (int k = 0; k <= max_task; ++k) t.columns.push_back({{"task " + std::to_string(k)}});
  t.columns.push_back({{"all"}});
  for (const Data* d : ds) {
    std::vector<Cell> row = {TextCell(d->name)};
    for (int k = 0; k <= max_task; ++k) {
      int n = 0, s = 0;
      for (auto* e : d->eps)
        if (e->task == k) ++n, s += e->success;
      row.push_back(n ? NumberCell(100.0 * s / n, kNaN, 0) : TextCell("–"));
    }
    row.push_back(NumberCell(100 * d->success_rate, kNaN, 1));
    t.rows.push_back(row);
  }
  return t;
}

void TradeoffFigure(Pipeline& pl, const Data& d, const std::vector<VariantResult>& rows) {
  pl.figures.Try("tradeoff_" + d.name + ".png",
                 "Accuracy-timeliness trade-off on " + d.name + " (unseen tasks, split seed 0): alpha swept from 0.01 to 1; dashed: mean simulator onset.",
                 [&](const std::string& path) {
                   LinePlot lp;
                   lp.title = "Trade-off, " + d.Title() + ", unseen";
                   lp.xlabel = "detection time (fraction of the episode)";
                   lp.ylabel = "bACC";
                   lp.xrange = std::make_pair(0.0, 1.0);
                   size_t c = 0;
                   for (const auto& v : rows) {
                     if (v.sets.empty()) continue;
                     std::vector<double> x, y;
                     for (const auto& pt : UnseenTradeoff(v.sets.front(), d.eps, d.splits.front()))
                       if (std::isfinite(pt.metrics.detection_time) && std::isfinite(pt.metrics.bacc))
                         x.push_back(pt.metrics.detection_time), y.push_back(pt.metrics.bacc);
                     if (x.empty()) continue;
                     Series s = Ser(v.label, x, y, kPalette[c++ % kPalette.size()]);
                     s.style = v.method == "hide-and-seek" ? "linespoints" : "lines";
                     lp.series.push_back(s);
                   }
                   const double onset = MeanOnsetFraction(d, d.splits.front().eval_unseen);
                   if (std::isfinite(onset)) lp.vlines.push_back({onset, "mean onset", "#888888"});
                   if (lp.series.empty()) {
                     lp.yrange = std::make_pair(0.0, 1.0);
                     lp.note = "no method has a defined bACC here: " + UndefinedBaccWhy(d, d.splits.front().eval_unseen);
                   }
                   WritePlot(lp, path, 1000, 620);
                 });
}

void DynamicsFigure(Pipeline& pl, const Data& d, const VariantResult& hns) {
  if (hns.sets.empty()) return;
  pl.figures.Try("dynamics_" + d.name + ".png",
                 "Score dynamics of Hide-and-Seek on " + d.name + " (split seed 0): mean ± sd over successes and failures, time normalised by episode length.",
                 [&](const std::string& path) {
                   Figure f;
                   f.title = "Score dynamics, " + d.Title();
                   f.columns = 3;
                   f.width = 1350;
                   f.height = 420;
                   const Split& s = d.splits.front();
                   std::vector<int> seen = s.eval_seen;
                   seen.insert(seen.end(), s.calib.begin(), s.calib.end());
                   const std::vector<std::pair<std::string, std::vector<int>>> parts = {
                       {"train", s.train}, {"eval seen", seen}, {"eval unseen", s.eval_unseen}};
                   const int bins = 50;
                   std::vector<double> x(bins);
                   for (int b = 0; b < bins; ++b) x[size_t(b)] = (b + 0.5) / bins;
                   for (const auto& [name, idx] : parts) {
                     LinePlot lp;
                     lp.title = name;
                     lp.xlabel = "normalised time";
                     lp.ylabel = "score";
                     lp.yrange = std::make_pair(0.0, 1.0);
                     for (int fail = 0; fail < 2; ++fail) {
                       std::vector<double> m, lo, hi;
                       Dynamics(hns.sets.front(), d, idx, fail == 1, bins, m, lo, hi);
                       if (!std::isfinite(m[0])) continue;
                       Series se = Ser(fail ? "failures" : "successes", x, m, fail ? "#d62728" : "#2ca02c");
                       se.lo = lo;
                       se.hi = hi;
                       lp.series.push_back(se);
                     }
                     f.panels.push_back(lp);
                   }
                   WriteFigure(f, path);
                 });
}

// Qualitative strips and the report's videos: eval episodes that have a video.
void EpisodeStrips(Pipeline& pl, const Data& d, const VariantResult& hns, int max_episodes) {
  if (hns.sets.empty()) return;
  const ScoreSet& s = hns.sets.front();
  const Split& split = d.splits.front();
  std::vector<int> chosen;
  std::set<int> in_unseen(split.eval_unseen.begin(), split.eval_unseen.end());
  std::set<int> in_train(split.train.begin(), split.train.end());
  for (int want_fail = 1; want_fail >= 0; --want_fail)
    for (size_t i = 0; i < d.eps.size() && int(chosen.size()) < max_episodes; ++i) {
      const auto* e = d.eps[i];
      if (e->video.empty() || in_train.count(int(i)) || e->success == bool(want_fail)) continue;
      if (std::count(chosen.begin(), chosen.end(), int(i))) continue;
      chosen.push_back(int(i));
      if (want_fail && chosen.size() * 2 >= size_t(max_episodes)) break;
    }
  for (int i : chosen) {
    const auto* e = d.eps[size_t(i)];
    const bool unseen = in_unseen.count(i) > 0;
    const detector::Band band = FitBand(s, d.eps, split, unseen, 0.2);
    const auto& c = s.curves[size_t(i)];
    const int alarm = detector::FirstAlarm(c, band);
    const int peak = int(std::max_element(c.begin(), c.end()) - c.begin());
    LinePlot lp;
    lp.title = d.name + " episode " + std::to_string(e->id) + " (" + (e->success ? "success" : "failure") + ", " +
               (unseen ? "unseen" : "seen") + " task)";
    lp.xlabel = "time (s)";
    lp.ylabel = "failure score";
    lp.yrange = std::make_pair(0.0, 1.05);
    std::vector<double> x, y, u;
    for (size_t t = 0; t < c.size(); ++t) {
      x.push_back(double((t + 1) * size_t(d.window)) / d.hz);
      y.push_back(c[t]);
      u.push_back(std::isfinite(band.upper(t)) ? std::min(1.05, band.upper(t)) : 1.05);
    }
    lp.series.push_back(Ser("score", x, y, "#1f77b4"));
    lp.series.push_back(Ser("conformal band (alpha 0.2)", x, u, "#d62728", true));
    std::vector<StripFrame> frames;
    const std::string video = (fs::path(d.dir) / e->video).string();
    auto frame_at = [&](int window_index) { return std::min(e->length - 1, (window_index + 1) * d.window - 1); };
    if (e->onset_step) {
      lp.vlines.push_back({double(*e->onset_step) / d.hz, "onset (" + std::string(core::FailureTypeName(e->failure_type)) + ")", "#555555"});
      frames.push_back({video, *e->onset_step, "onset, t = " + Data::Fmt(double(*e->onset_step) / d.hz, 1) + " s"});
    }
    if (alarm >= 0) {
      lp.vlines.push_back({x[size_t(alarm)], "alarm", "#d62728"});
      frames.push_back({video, frame_at(alarm), "alarm, t = " + Data::Fmt(x[size_t(alarm)], 1) + " s"});
    }
    frames.push_back({video, frame_at(peak), "peak score, t = " + Data::Fmt(x[size_t(peak)], 1) + " s"});
    const std::string stem = d.name + "_ep" + std::to_string(e->id);
    pl.figures.Try("strip_" + stem + ".png", "Episode strip: " + lp.title + ", frames at onset, alarm and peak.",
                   [&](const std::string& path) { WriteEpisodeStrip(lp, frames, path); });
    // the report's video beside its curve
    try {
      const fs::path vdst = fs::path(pl.results_dir) / "videos" / (stem + ".mp4");
      fs::create_directories(vdst.parent_path());
      core::WriteFileAtomic(vdst.string(), core::ReadFile(video));
      const std::string curve = "curve_" + stem + ".png";
      WritePlot(lp, (fs::path(pl.figures.dir) / curve).string(), 640, 400);
      pl.videos.push_back({"videos/" + stem + ".mp4", "figures/" + curve});
      pl.video_captions.push_back(lp.title);
    } catch (const std::exception& ex) {
      ++pl.figures.errors;
      std::fprintf(stderr, "fdbench: video for %s failed: %s\n", stem.c_str(), ex.what());
    }
  }
}

// ---- the closed loop (issue 18) --------------------------------------------------------------

std::string Joined(const std::vector<std::string>& parts) {
  std::string s;
  for (const std::string& x : parts) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The strongest baseline of each family in a dataset's main rows (the highest mean of seen and
// unseen bACC, ties to the earlier row), families in table order, each with the config it ran at.
// Where one of the two is undefined on a split (its episodes are of one class, the same for every
// method), the other one alone scores that split.
std::vector<std::pair<std::string, json>> StrongestPerFamily(const std::vector<VariantResult>& rows) {
  std::vector<std::string> families;
  std::map<std::string, std::pair<double, size_t>> best;  // family -> (score, row)
  for (size_t r = 0; r < rows.size(); ++r) {
    const VariantResult& v = rows[r];
    if (v.method == "hide-and-seek" || v.sets.empty() || !v.skipped.empty() || !v.error.empty()) continue;
    const double score = v.Stat([](const SplitResult& s) {
                            const bool seen = std::isfinite(s.seen.bacc), unseen = std::isfinite(s.unseen.bacc);
                            if (seen && unseen) return 0.5 * (s.seen.bacc + s.unseen.bacc);
                            return seen ? s.seen.bacc : unseen ? s.unseen.bacc : kNaN;
                          }).mean;
    if (!std::isfinite(score)) continue;
    const std::string family = FamilyName(v.method);
    auto it = best.find(family);
    if (it == best.end()) {
      best.emplace(family, std::make_pair(score, r));
      families.push_back(family);
    } else if (score > it->second.first) {
      it->second = {score, r};
    }
  }
  std::vector<std::pair<std::string, json>> out;
  for (const std::string& f : families) {
    const VariantResult& v = rows[best.at(f).second];
    out.push_back({v.method, v.sets.front().config});
  }
  return out;
}

// What the closed-loop stage of one dataset runs, and the key of its stamp.
struct StagePlan {
  ClosedLoopConfig c;
  json key;
  std::vector<std::string> chosen;  // the sweep's baselines, for the table note
};

StagePlan PlanClosedLoop(const Pipeline& pl, const Data& d, const std::vector<VariantResult>& rows, uint64_t seed) {
  const Preset& p = pl.p;
  const VariantResult& hns = rows.front();
  if (hns.method != "hide-and-seek" || hns.sets.empty() || hns.sets.front().model_path.empty())
    throw Error("closed loop on " + d.name + ": no saved Hide-and-Seek detector of split seed 0" +
                (hns.error.empty() ? std::string() : " (" + hns.error + ")"));
  // the closed loop calibrates on the successes outside split seed 0's training episodes, the
  // ones this detector was trained on
  const Split& s0 = d.splits.front();
  const Split check = EvalSplits(d.rd.dataset, d.eps, 1).front();
  if (s0.seed != check.seed || s0.train != check.train)
    throw Error("closed loop on " + d.name + ": the main table's first split is not the closed loop's split seed 0");
  StagePlan sp;
  ClosedLoopConfig& c = sp.c;
  c.suite = d.suite;
  c.policy = d.policy;
  c.tasks = p.closed_loop_tasks;
  c.episodes_per_task = p.closed_loop_episodes;
  c.seed = seed + 1;  // fresh episodes: none of them trained or calibrated the detector
  c.detector = hns.sets.front().model_path;
  c.train_data = d.dir;
  c.alpha = 0.2;
  c.on_alarm = OnAlarm::kTakeover;
  c.sweep_alphas = p.closed_loop_alphas;
  for (const auto& [method, config] : StrongestPerFamily(rows)) {
    c.sweep_methods.push_back(method);
    c.sweep_configs[method] = config;
    sp.chosen.push_back(DisplayName(method) + " (" + FamilyName(method) + ")");
  }
  c.jobs = pl.jobs;
  c.quiet = pl.quiet;
  c.name = d.name;
  c.out = (fs::path(pl.run_dir) / "closed_loop" / d.name).string();
  const std::string bytes = core::ReadFile(c.detector);
  sp.key = {{"version", 1},
            {"dataset", d.ctx.dataset_key},
            {"detector", c.detector},
            {"detector_fnv1a", core::Fnv1a64(bytes.data(), bytes.size())},
            {"tasks", c.tasks},
            {"episodes_per_task", c.episodes_per_task},
            {"seed", c.seed},
            {"alpha", *c.alpha},
            {"on_alarm", OnAlarmName(c.on_alarm)},
            {"takeover_steps", c.takeover_steps},
            {"sweep_alphas", c.sweep_alphas},
            {"sweep_methods", c.sweep_methods},
            {"sweep_configs", c.sweep_configs}};
  return sp;
}

std::vector<std::string> StageTables(const std::string& name) { return {"closed_loop_" + name, "assistance_" + name}; }

struct StageResult {
  std::vector<Table> tables;  // empty: no finished stage
  double seconds = 0;
  bool figure = false;
};

// The stage's tables when its stamp matches `key` (a finished stage); no tables otherwise.
StageResult StampedStage(const ClosedLoopConfig& c, const json& key) {
  const fs::path out(c.out), stamp = out / "paper_stage.json";
  StageResult r;
  if (!fs::exists(stamp)) return r;
  try {  // a stamp from another key, or tables gone: run again
    const json j = json::parse(core::ReadFile(stamp.string()));
    if (j.at("key") != key) return r;
    for (const std::string& id : StageTables(c.name))
      r.tables.push_back(TableFromJson(json::parse(core::ReadFile((out / "tables" / (id + ".json")).string()))));
    r.seconds = j.at("seconds").get<double>();
    r.figure = j.at("figure").get<bool>();
  } catch (const std::exception&) {
    r.tables.clear();
  }
  return r;
}

// Runs the stage's closed loop and stamps it (on whichever rank runs it).
StageResult RunStage(const ClosedLoopConfig& c, const json& key) {
  const ClosedLoopResult cl = RunClosedLoop(c);
  const StageResult r{{cl.table, *cl.sweep_table}, cl.summary.seconds, !cl.figure.empty()};
  // prepare_seconds: the stage's part before its episodes (fdbench plan adds it to the
  // episodes' own records)
  core::WriteFileAtomic((fs::path(c.out) / "paper_stage.json").string(),
                        json{{"key", key}, {"seconds", r.seconds}, {"prepare_seconds", cl.summary.prepare_seconds},
                             {"figure", r.figure}}
                                .dump(1) +
                            "\n");
  return r;
}

// Takeover on fresh episodes of the dataset's policy, driven by Hide-and-Seek's split-seed-0
// detector of the main table and judged along the assistance curve beside the strongest baseline
// of each family (refitted on the same training episodes at the configs the table used). Cached
// in RUN/closed_loop/NAME/ under a key of everything that decides it; returns its seconds.
double ClosedLoopStage(Pipeline& pl, const Data& d, const StagePlan& sp) {
  const ClosedLoopConfig& c = sp.c;
  const fs::path out(c.out);
  StageResult r = StampedStage(c, sp.key);
  if (r.tables.size() != StageTables(c.name).size()) r = RunStage(c, sp.key);
  std::vector<Table>& tables = r.tables;
  const std::vector<std::string>& chosen = sp.chosen;
  tables[1].notes.push_back("baselines on the curve: the strongest of each family in the main table (mean of seen and "
                            "unseen bACC, or the defined one): " + (chosen.empty() ? std::string("none ran") : Joined(chosen)));
  for (const Table& t : tables) pl.Publish(t);
  if (r.figure)
    pl.figures.Try("assistance_" + d.name + ".png",
                   "Assistance curve of " + d.name + ": success with takeover by the scripted expert against "
                   "interventions per episode as alpha sweeps, Hide-and-Seek and the strongest baseline of each family; "
                   "no monitor and an oracle intervening at the simulator's onset as references (fresh episodes, "
                   "collection seed " + std::to_string(c.seed) + ").",
                   [&](const std::string& path) {
                     fs::create_directories(fs::path(path).parent_path());
                     fs::copy_file(out / "figures" / ("assistance_" + d.name + ".png"), path,
                                   fs::copy_options::overwrite_existing);
                   });
  return r.seconds;
}

void WriteReport(Pipeline& pl, const json& provenance, const std::string& title, const std::string& policies) {
  Report r(title);
  r.Paragraph(std::string("Every table below is also in results/tables/ as Markdown, LaTeX, CSV and JSON. ") +
              (policies == "learned"
                   ? "Numbers come from small vision-language policies behaviour-cloned on the scripted "
                     "expert's demonstrations (openvla-bc, pi0-bc, pi05-bc; docs/learned-policies.md), "
                     "failing by themselves, not from real VLAs; "
                   : "Numbers come from the scripted competence stand-ins of docs/policies.md, not from real VLAs; ") +
              "see the README for how they compare with the paper.");
  auto closed_loop = [](const std::string& name) {
    return name.rfind("closed_loop_", 0) == 0 || name.rfind("assistance_", 0) == 0 ||
           name.rfind("figures/assistance_", 0) == 0;
  };
  r.Section("tables", "Tables");
  for (const Table& t : pl.tables)
    if (!closed_loop(t.id)) r.AddTable(t);
  r.Section("figures", "Figures");
  for (const auto& [png, caption] : pl.figures.list)
    if (png.find("/curve_") == std::string::npos && !closed_loop(png)) r.AddFigure(png, caption);
  r.Section("closed-loop", "Closed loop: takeover on the first alarm");
  r.Paragraph("Each policy runs fresh episodes (the next collection seed) with the Monitor inside the rollout; on "
              "the first alarm the scripted expert takes over from the true state, standing in for a human "
              "operator. Every episode is also continued from a copy of the simulator's state as if no monitor "
              "were there, so each alarm is judged necessary or not, and rescued, harmful or neutral "
              "(docs/closed-loop.md). The detectors are the main table's split-seed-0 fits.");
  for (const Table& t : pl.tables)
    if (closed_loop(t.id)) r.AddTable(t);
  for (const auto& [png, caption] : pl.figures.list)
    if (closed_loop(png)) r.AddFigure(png, caption);
  if (!pl.videos.empty()) {
    r.Section("videos", "Rollout videos and their score curves");
    for (size_t i = 0; i < pl.videos.size(); ++i) r.AddVideo(pl.videos[i].first, pl.videos[i].second, pl.video_captions[i]);
  }
  if (!pl.tuning_log.empty()) {
    r.Section("tuning", "Baseline configurations chosen on seen tasks");
    for (const auto& l : pl.tuning_log) r.Paragraph(l);
  }
  r.Section("provenance", "Provenance");
  r.Provenance(provenance);
  r.Write((fs::path(pl.results_dir) / "index.html").string());
}

}  // namespace

void RunFitItem(const json& spec, int jobs) {
  const std::string dir = spec.at("data").get<std::string>(), cache_dir = spec.at("cache_dir").get<std::string>();
  auto& data = WorkerData();
  const std::string cache_root = fs::path(cache_dir).parent_path().string();
  auto load = [&](const json& j) -> Data& {  // a collected dataset, loaded once per rank
    const std::string at = j.at("data").get<std::string>();
    if (!data.count(at)) {
      auto d = std::make_unique<Data>();
      d->suite = j.at("suite").get<std::string>();
      d->policy = j.at("policy").get<std::string>();
      d->name = j.at("name").get<std::string>();
      d->dir = at;
      d->hns_preset = j.at("hns_preset").get<std::string>();
      LoadData(*d, cache_root, jobs, true);
      data[at] = std::move(d);
    }
    return *data.at(at);
  };
  if (!data.count(dir)) {
    const json parts = spec.value("parts", json::array());
    if (parts.empty()) {
      load(spec);
    } else {  // the engine shift: the combined dataset (its splits come with each item)
      if (parts.size() != 2) throw Error(dir + ": an engine-shift work item names " + std::to_string(parts.size()) + " datasets, not 2");
      Data& train = load(parts[0]);
      Data& eval = load(parts[1]);
      data[dir] = std::make_unique<Data>(ShiftData(train, eval, cache_root, spec.at("name").get<std::string>()));
    }
  }
  Data& d = *data.at(dir);
  if (d.ctx.dataset_key != spec.at("dataset_key").get<std::string>())
    throw Error(dir + ": this rank reads other data there than rank 0 (dataset key " + d.ctx.dataset_key + ", rank 0 " +
                spec.at("dataset_key").get<std::string>() + "); the run folder must be on storage every rank shares");
  d.ctx.cache_dir = cache_dir;
  d.ctx.threads = jobs;
  d.ctx.checkpoint_seconds = spec.at("checkpoint_seconds").get<double>();
  const json& r = spec.at("run");
  const MethodRun run{r.at("label").get<std::string>(), r.at("method").get<std::string>(), r.at("config"),
                      r.at("layer").get<int>()};
  const Split split = SplitFromJson(spec.at("split"));
  for (const auto* v : {&split.train, &split.calib, &split.eval_seen, &split.eval_unseen})
    for (int i : *v)
      if (i < 0 || size_t(i) >= d.eps.size()) throw Error(dir + ": a work item's split names episode index " + std::to_string(i));
  RunContext ctx = d.ctx;
  ctx.window = spec.at("window").get<int>();
  if (CacheEntry(run, split, d.eps, ctx) != spec.at("entry").get<std::string>())
    throw Error(dir + ": this rank's cache entry for " + run.label + " differs from rank 0's");
  RunPlanned(d, run, split, ctx.window);
}

std::vector<std::pair<std::string, std::string>> PaperPolicies(const std::string& policies) {
  if (policies == "learned") return {{"libero10", "openvla-bc"}, {"libero10", "pi0-bc"}, {"vlabench", "pi05-bc"}};
  if (policies == "standins") return {{"libero10", "openvla"}, {"libero10", "pi0"}, {"vlabench", "pi05"}};
  throw Error("paper: --policies must be learned or standins, not '" + policies + "'");
}

PaperSummary RunPaper(const PaperConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  const Preset& p = config.preset;
  if (config.jobs < 1) throw Error("paper: --jobs must be >= 1");
  if (!GnuplotAvailable()) throw Error("paper: gnuplot (with the pngcairo terminal) is not on PATH; run scripts/install-deps.sh");
  // one process per run folder: a second fails at once, naming the first one's pid
  const core::DirLock lock(config.run_dir, "run folder");
  fs::create_directories(config.results_dir);
  Pipeline pl(p, config.run_dir, config.results_dir, config.jobs, config.quiet);

  // 1. rollouts (resumable)
  std::vector<Data> data;
  for (const auto& [suite, policy] : PaperPolicies(config.policies))
    data.push_back(MakeData(suite, policy, config.run_dir));
  for (const Data& d : data) {
    const bool vlab = d.suite == "vlabench" && p.vlabench_episodes_per_task > 0;
    CollectData(d, p, config.jobs, config.quiet, config.seed, vlab ? p.vlabench_episodes_per_task : p.episodes_per_task);
  }
  // the paper's third setting (Table 3): the xArm on Bullet, both suites by one stand-in
  // and the engine shift: CUBE on MuJoCo too (data[5])
  for (const char* suite : {"cube", "kitchen", "cube-mujoco"}) {
    data.push_back(MakeData(suite, kXArmPolicy, config.run_dir));
    data.back().hns_preset = "real-robot";  // the paper's settings for its xArm
  }
  for (size_t k = 3; k < data.size(); ++k)
    CollectData(data[k], p, config.jobs, config.quiet, config.seed, p.xarm_episodes_per_task);
  const std::string cache_root = (fs::path(config.run_dir) / "cache").string();
  for (size_t k = 0; k < data.size(); ++k) {
    Data& d = data[k];
    LoadData(d, cache_root, config.jobs, config.quiet);
    d.ctx.checkpoint_seconds = config.checkpoint_seconds;
    d.splits = k < 3 ? pl.Splits(d, p.seeds, ProtocolConfig{}) : pl.Splits(d, p.seeds, kXArmProtocol, &d.dropped_splits);
  }
  std::vector<Data*> libero = {&data[0], &data[1]}, vlab = {&data[2]}, all = {&data[0], &data[1], &data[2]};
  std::vector<Data*> xarm = {&data[3], &data[4]}, cube_mujoco = {&data[5]};
  std::vector<Data*> every = {&data[0], &data[1], &data[2], &data[3], &data[4], &data[5]};
  // the engine shift's combined datasets: fitted on Bullet, scored on MuJoCo, and back
  std::vector<Data> shift;
  shift.reserve(2);  // `parts` point into `data`; nothing points into `shift` but `crossed`
  for (auto [a, b] : {std::pair{&data[3], &data[5]}, std::pair{&data[5], &data[3]}}) {
    shift.push_back(ShiftData(*a, *b, cache_root));
    shift.back().splits = ShiftSplits(shift.back(), *a, *b);
  }
  std::vector<Data*> crossed = {&shift[0], &shift[1]};

  // 2. main tables
  auto main_l = pl.RunMain(libero);
  auto main_v = pl.RunMain(vlab);
  auto main_x = pl.RunMain(xarm, kTable3Methods);
  auto main_shift = pl.RunMain(cube_mujoco, kTable3Methods);
  {
    auto crossed_rows = pl.RunMain(crossed, kTable3Methods);
    main_shift.insert(crossed_rows.begin(), crossed_rows.end());
    main_shift[data[3].name] = main_x.at(data[3].name);
  }
  std::map<std::string, std::vector<VariantResult>> main_all = main_l;
  main_all.insert(main_v.begin(), main_v.end());
  pl.Publish(StatsTable(every));
  pl.Publish(SuccessTable(every));
  pl.Publish(MainTable("table1_libero10", "Table 1: LIBERO-10 with the openvla and pi0 stand-ins", libero, main_l, p, pl.tuning_log));
  pl.Publish(MainTable("table2_vlabench", "Table 2: VLABench with the pi05 stand-in", vlab, main_v, p, pl.tuning_log));
  {
    Table t3 = MainTable("table3_xarm",
                         "Table 3: the xArm 6 on Bullet, CUBE and KITCHEN, with the " + std::string(kXArmPolicy) + " stand-in",
                         xarm, main_x, p, pl.tuning_log);
    t3.notes.push_back(
        "The paper's real xArm ran pi0.5 fine-tuned on 25 demonstrations per task; no learned policy drives these suites "
        "yet, so the competence stand-in whose success on them is closest to the paper's (CUBE 61.2 %, KITCHEN 63.7 %) "
        "stands in. Split: 3 seen and 1 unseen task, each seen task's rollouts 60 / 10 / 30 into train / calibration / "
        "eval-seen (the paper's 72 / 12 / 36 / 40 at 40 rollouts per task).");
    for (const Data* d : xarm) t3.notes.insert(t3.notes.end(), d->dropped_splits.begin(), d->dropped_splits.end());
    pl.Publish(t3);
  }
  {
    Table es = EngineShiftTable(data[3], data[5], shift[0], shift[1], main_shift, p);
    for (const Data* d : {&data[3], &data[5]})
      es.notes.insert(es.notes.end(), d->dropped_splits.begin(), d->dropped_splits.end());
    pl.Publish(es);
  }
  pl.Publish(FieldTable(all, main_all, p));
  pl.Publish(RateIntervalTable(all, main_all, p));
  pl.Publish(HorizonTable(all, main_all, p));
  pl.Publish(PatienceTable(all, main_all, p));

  // 3. ablations (LIBERO-10, as in the paper; the refitting ones on the preset's policies)
  std::vector<Data*> abl;
  for (size_t k = 0; k < libero.size(); ++k)
    if (p.ablation_libero.empty() || std::count(p.ablation_libero.begin(), p.ablation_libero.end(), int(k)))
      abl.push_back(libero[k]);
  const int ae = p.ablation_epochs, aw = p.ablation_warmup;
  {
    const std::vector<std::string> arch = {"mlp", "gru", "transformer", "lstm"};
    pl.Publish(pl.Ablation("ablation_architecture", "Ablation: detector backbone", abl, {"MLP", "GRU", "Transformer", "LSTM (ours)"},
                           [&](const Data& d, size_t i) { return HnsJson(d, ae, aw, [&](auto& c) { c.backbone = arch[i]; }); }));
    const std::vector<std::string> loss = {"inter-only", "intra-only", "hide-and-seek"};
    pl.Publish(pl.Ablation("ablation_loss", "Ablation: loss components", abl, {"L_inter only", "L_intra only", "L_inter + L_intra (ours)"},
                           [&](const Data& d, size_t i) { return HnsJson(d, ae, aw, [&](auto& c) { c.loss = loss[i]; }); }));
    pl.Publish(pl.Ablation("ablation_uniform", "Ablation: uniform trajectory-level labelling vs ours", abl, {"Uniform labelling", "Hide-and-Seek (ours)"},
                           [&](const Data& d, size_t i) { return HnsJson(d, ae, aw, [&](auto& c) { if (i == 0) c.loss = "uniform"; }); }));
  }
  {  // the margin grid (pi0, as in the paper)
    std::vector<std::string> labels;
    std::vector<std::pair<float, float>> grid;
    for (float r : p.margins_inter)
      for (float o : p.margins_intra) {
        grid.push_back({r, o});
        labels.push_back("m_r = " + Data::Fmt(r, 1) + ", m_o = " + Data::Fmt(o, 1));
      }
    std::map<std::string, std::vector<VariantResult>> keep;
    std::vector<Data*> pi0 = {&data[1]};
    pl.Publish(pl.Ablation("ablation_margins", "Ablation: margin grid (m_r x m_o)", pi0, labels,
                           [&](const Data& d, size_t i) {
                             return HnsJson(d, ae, aw, [&](auto& c) { c.margin_inter = grid[i].first, c.margin_intra = grid[i].second; });
                           }, &keep));
    pl.figures.Try("margin_heatmap.png", "bACC (average of seen and unseen) over the margin grid, " + data[1].name + ".",
                   [&](const std::string& path) {
                     Heatmap h;
                     h.title = "bACC over margins, " + data[1].Title();
                     h.xlabel = "m_o (intra)";
                     h.ylabel = "m_r (inter)";
                     for (float o : p.margins_intra) h.xticks.push_back(Data::Fmt(o, 1));
                     for (float r : p.margins_inter) h.yticks.push_back(Data::Fmt(r, 1));
                     h.digits = 3;
                     const auto& v = keep[data[1].name];
                     for (size_t a = 0; a < p.margins_inter.size(); ++a) {
                       h.values.emplace_back();
                       for (size_t b = 0; b < p.margins_intra.size(); ++b)
                         h.values.back().push_back(v[a * p.margins_intra.size() + b].Stat([](const SplitResult& r) { return 0.5 * (r.seen.bacc + r.unseen.bacc); }).mean);
                     }
                     WriteHeatmap(h, path);
                   });
  }
  {  // window sizes: every method's windows change with w, so this reruns Hide-and-Seek only
    std::map<std::string, std::vector<VariantResult>> keep;
    std::vector<std::string> labels;
    for (int w : p.windows) labels.push_back("w = " + std::to_string(w));
    // each window needs its own context (the cache key and the pooling use ctx.window)
    Table t;
    t.id = "ablation_window";
    t.title = "Ablation: window size w";
    std::vector<const Data*> cds(abl.begin(), abl.end());
    t.caption = Caption(p, cds, p.ablation_seeds, ae, "The window of every row is its own w (the table's other columns use each policy's preset window).");
    t.columns = {{{"", "Variant"}}};
    for (auto& c : BaccColumns(cds)) t.columns.push_back(c);
    std::vector<std::vector<VariantResult>> per(abl.size());
    {
      std::vector<Planned> plan;
      for (Data* d : abl)
        for (const Split& s : pl.Splits(*d, p.ablation_seeds, {}))
          for (size_t i = 0; i < p.windows.size(); ++i)
            plan.push_back({d, {labels[i], "hide-and-seek", HnsJson(*d, ae, aw), -1}, s, p.windows[i]});
      pl.runner.Prefetch(plan);
    }
    for (size_t k = 0; k < abl.size(); ++k) {
      Data& d = *abl[k];
      const auto splits = pl.Splits(d, p.ablation_seeds, {});
      core::ProgressBar bar("window " + d.name, p.windows.size() * splits.size(), config.quiet);
      const int saved = d.ctx.window;
      for (size_t i = 0; i < p.windows.size(); ++i) {
        d.ctx.window = p.windows[i];
        per[k].push_back(pl.runner.Run(d, {labels[i], "hide-and-seek", HnsJson(d, ae, aw), -1}, splits, &bar));
      }
      d.ctx.window = saved;
    }
    for (size_t i = 0; i < p.windows.size(); ++i) {
      std::vector<Cell> row = {TextCell(labels[i])};
      for (size_t k = 0; k < abl.size(); ++k)
        for (auto& c : MetricCells(per[k][i], false)) row.push_back(c);
      t.rows.push_back(row);
    }
    for (auto& v : per) AddMethodNotes(t, v);
    pl.Publish(t);
    pl.figures.Try("window_size.png", "bACC (average of seen and unseen) against the window size w.", [&](const std::string& path) {
      LinePlot lp;
      lp.title = "Effect of the window size";
      lp.xlabel = "window size w (steps)";
      lp.ylabel = "bACC (seen + unseen) / 2";
      std::vector<std::string> undefined;
      for (size_t k = 0; k < abl.size(); ++k) {
        std::vector<double> x, y;
        for (size_t i = 0; i < p.windows.size(); ++i) {
          const double v = per[k][i].Stat([](const SplitResult& r) { return 0.5 * (r.seen.bacc + r.unseen.bacc); }).mean;
          if (std::isfinite(v)) x.push_back(p.windows[i]), y.push_back(v);
        }
        if (x.empty()) {  // named in the panel's note instead of drawn
          undefined.push_back(abl[k]->Title());
          continue;
        }
        Series s = Ser(abl[k]->Title(), x, y, kPalette[k]);
        s.style = "linespoints";
        lp.series.push_back(s);
      }
      if (!undefined.empty())
        lp.note = "no line for " + Joined(undefined) + ": bACC undefined on the seen or unseen tasks (one class)";
      WritePlot(lp, path, 800, 500);
    });
  }
  {  // onset proxy, with the estimated onset of each proxy
    const std::vector<std::string> proxy = {"oracle", "peak", "spike"};
    const std::vector<std::string> labels = {"Oracle (simulator onset)", "t_max", "t_onset (ours)"};
    Table t;
    t.id = "ablation_onset_proxy";
    t.title = "Ablation: failure onset proxy of L_intra";
    std::vector<const Data*> cds(abl.begin(), abl.end());
    t.caption = Caption(p, cds, p.ablation_seeds, ae, "Estimated onset: the proxy's window over the episode's windows, mean over eval failures (oracle: the simulator's onset); sim onset for reference.");
    t.columns = {{{"", "", "Proxy"}}};
    for (const Data* d : cds) {
      t.columns.push_back({{d->Title(), "", "Estimated onset"}});
      for (const char* split : {"Seen", "Unseen"})
        for (const auto& m : kMetricNames) t.columns.push_back({{d->Title(), split, m}});
    }
    std::vector<std::vector<Cell>> rows(labels.size());
    for (size_t i = 0; i < labels.size(); ++i) rows[i].push_back(TextCell(labels[i]));
    {
      std::vector<Planned> plan;
      for (Data* d : abl)
        for (const Split& s : pl.Splits(*d, p.ablation_seeds, {}))
          for (size_t i = 0; i < labels.size(); ++i)
            plan.push_back({d, {labels[i], "hide-and-seek", HnsJson(*d, ae, aw, [&](auto& c) { c.onset_proxy = proxy[i]; }), -1}, s, d->ctx.window});
      pl.runner.Prefetch(plan);
    }
    for (Data* dp : abl) {
      Data& d = *dp;
      const auto splits = pl.Splits(d, p.ablation_seeds, {});
      core::ProgressBar bar("onset " + d.name, labels.size() * splits.size(), config.quiet);
      for (size_t i = 0; i < labels.size(); ++i) {
        VariantResult v = pl.runner.Run(d, {labels[i], "hide-and-seek", HnsJson(d, ae, aw, [&](auto& c) { c.onset_proxy = proxy[i]; }), -1}, splits, &bar);
        std::vector<double> est;
        for (size_t k = 0; k < v.sets.size(); ++k) {
          double sum = 0;
          int n = 0;
          const Split& s = splits[k];
          std::vector<int> ev = s.eval_seen;
          ev.insert(ev.end(), s.eval_unseen.begin(), s.eval_unseen.end());
          for (int e : ev) {
            const auto* ep = d.eps[size_t(e)];
            if (ep->success) continue;
            const auto& c = v.sets[k].curves[size_t(e)];
            int at = -1;
            if (proxy[i] == "oracle") at = OnsetWindow(*ep, d.window);
            else if (proxy[i] == "peak") at = int(std::max_element(c.begin(), c.end()) - c.begin());
            else at = detector::ProxyOnset(c.data(), int(c.size()));
            if (at >= 0) sum += double(at) / double(c.size()), ++n;
          }
          est.push_back(n ? sum / n : kNaN);
        }
        const MeanSd m = Summarize(est);
        rows[i].push_back(v.sets.empty() ? TextCell("–") : NumberCell(m.mean, kNaN, 3));
        for (auto& c : MetricCells(v, true)) rows[i].push_back(c);
        AddMethodNotes(t, {v});
      }
    }
    t.rows = rows;
    pl.Publish(t);
  }
  {  // thresholding and detection lag: from the main runs, no refit
    Table t;
    t.id = "ablation_thresholding";
    t.title = "Ablation: thresholding strategy";
    std::vector<const Data*> cds(libero.begin(), libero.end());
    t.caption = Caption(p, cds, p.seeds, p.epochs, "Same fitted detectors as Table 1; only the threshold differs.");
    t.columns = {{{"", "", "Thresholding"}}};
    for (auto& c : FullColumns(cds)) t.columns.push_back(c);
    struct Variant {
      std::string label;
      Threshold kind;
      ScoreScale scale;
    };
    const std::vector<Variant> th = {{"Fixed (zeta = 0.5)", Threshold::kFixed, ScoreScale::kProbability},
                                     {"Split CP", Threshold::kSplit, ScoreScale::kProbability},
                                     {"Functional CP (ours)", Threshold::kFunctional, ScoreScale::kProbability},
                                     {"Functional CP on logit(s)", Threshold::kFunctional, ScoreScale::kLogit}};
    for (const auto& [label, kind, scale] : th) {
      std::vector<Cell> row = {TextCell(label)};
      for (const Data* d : libero) {
        VariantResult v = main_l.at(d->name).front();  // Hide-and-Seek is the first row
        v.results.clear();
        EvalOptions eo;
        eo.threshold = kind;
        eo.scale = scale;
        for (size_t k = 0; k < v.sets.size(); ++k) v.results.push_back(Evaluate(v.sets[k], d->eps, d->splits[k], eo));
        for (auto& c : MetricCells(v, true)) row.push_back(c);
      }
      t.rows.push_back(row);
    }
    pl.Publish(t);

    Table lag;
    lag.id = "detection_lag";
    lag.title = "Detection lag against the simulator's failure onset";
    lag.caption = Caption(p, cds, p.seeds, p.epochs,
                          "Delta t = first alarm - simulator onset, in seconds, mean over detected failures with a known onset (negative: the alarm comes before the onset); detection time = first alarm / episode length over detected failures. Unseen tasks.");
    lag.columns = {{{"", "Method"}}};
    for (const Data* d : cds)
      for (const char* c : {"Delta t (s)", "Detection time", "Detected failures"}) lag.columns.push_back({{d->Title(), c}});
    const auto& first = main_l.at(libero.front()->name);
    for (size_t r = 0; r < first.size(); ++r) {
      std::vector<Cell> row = {TextCell(first[r].label)};
      for (const Data* d : libero) {
        const auto& v = main_l.at(d->name)[r];
        if (v.sets.empty()) {
          for (auto& c : NotRun(v, 3)) row.push_back(c);
          continue;
        }
        const double sec_per_window = double(d->window) / d->hz;
        const MeanSd l = v.Stat([&](const SplitResult& s) { return s.unseen.lag * sec_per_window; });
        const MeanSd dt = v.Stat([](const SplitResult& s) { return s.unseen.detection_time; });
        // the share of failures detected: the TPR (averaged over alpha like every rate; the
        // per-alpha counts are not carried through the average)
        const MeanSd tp = v.Stat([](const SplitResult& s) { return s.unseen.tpr; });
        row.push_back(NumberCell(l.mean, l.sd, 2));
        row.push_back(NumberCell(dt.mean, dt.sd, 3));
        row.push_back(NumberCell(tp.mean, tp.sd, 3));
      }
      lag.rows.push_back(row);
    }
    pl.Publish(lag);
  }
  {  // layer-wise (openvla layers against their average)
    Data& d = data[0];
    const auto& e0 = *d.eps.front();
    const int L = e0.layers ? int(e0.layers->shape[1]) : 0;
    Table t;
    t.id = "ablation_layers";
    const bool learned = policies::IsLearnedPolicy(d.policy);
    t.title = learned ? "Ablation: " + d.policy + " trunk layers against its embedding"
                      : "Ablation: openvla layers against their average";
    t.caption = Caption(p, {&d}, p.ablation_seeds, ae,
                        learned ? "Hide-and-Seek trained on one trunk layer's state z_t^(l) per row; the last row uses "
                                  "the policy's embedding (the head's states at the 7 token predictions, averaged)."
                                : "Hide-and-Seek trained on one layer's features h_t^(l) per row; the last row uses the layer average (the default embedding).");
    t.columns = {{{"", "Input"}}};
    for (auto& c : BaccColumns({&d})) t.columns.push_back(c);
    std::vector<double> xs, seen_b, unseen_b;
    double avg_seen = kNaN, avg_unseen = kNaN;
    const auto splits = pl.Splits(d, p.ablation_seeds, {});
    std::vector<int> layers;
    for (int l = 0; l < L; ++l)  // a preset's negative layer counts from the last
      if (p.layers.empty() || std::count(p.layers.begin(), p.layers.end(), l) ||
          std::count(p.layers.begin(), p.layers.end(), l - L))
        layers.push_back(l);
    layers.push_back(-1);  // the average
    auto label_of = [&](int l) {
      return l < 0 ? (learned ? "policy embedding (ours)" : "layer average (ours)") : "layer " + std::to_string(l);
    };
    {
      std::vector<Planned> plan;
      for (int l : layers)
        for (const Split& s : splits) plan.push_back({&d, {label_of(l), "hide-and-seek", HnsJson(d, ae, aw), l}, s, d.ctx.window});
      pl.runner.Prefetch(plan);
    }
    core::ProgressBar bar("layers " + d.name, layers.size() * splits.size(), config.quiet);
    for (int l : layers) {
      const bool average = l < 0;
      const std::string label = label_of(l);
      VariantResult v = pl.runner.Run(d, {label, "hide-and-seek", HnsJson(d, ae, aw), l}, splits, &bar);
      std::vector<Cell> row = {TextCell(label)};
      for (auto& c : MetricCells(v, false)) row.push_back(c);
      t.rows.push_back(row);
      AddMethodNotes(t, {v});
      const double s = v.Stat([](const SplitResult& r) { return r.seen.bacc; }).mean;
      const double u = v.Stat([](const SplitResult& r) { return r.unseen.bacc; }).mean;
      if (average) avg_seen = s, avg_unseen = u;
      else xs.push_back(l), seen_b.push_back(s), unseen_b.push_back(u);
    }
    if (L == 0) t.notes.push_back("the openvla dataset has no per-layer features");
    else if (int(layers.size()) - 1 < L)
      t.notes.push_back("preset " + p.name + " runs " + std::to_string(layers.size() - 1) + " of the " + std::to_string(L) + " layers");
    pl.Publish(t);
    if (!xs.empty())
      pl.figures.Try("layers.png", "Layer-wise ablation on " + d.name + ": bACC per layer; dashed: the " +
                     (learned ? "policy embedding" : "layer average") + ".", [&](const std::string& path) {
        Figure f;
        f.title = "Layer-wise ablation, " + d.Title();
        f.columns = 2;
        f.width = 1100;
        f.height = 440;
        for (int pass = 0; pass < 2; ++pass) {
          LinePlot lp;
          lp.title = pass ? "unseen tasks" : "seen tasks";
          lp.xlabel = "layer";
          lp.ylabel = "bACC";
          const auto& b = pass ? unseen_b : seen_b;
          if (std::any_of(b.begin(), b.end(), [](double v) { return std::isfinite(v); })) {
            Series s = Ser("single layer", xs, b, "#1f77b4");
            s.style = "linespoints";
            lp.series.push_back(s);
          }
          const double a = pass ? avg_unseen : avg_seen;
          if (std::isfinite(a))
            lp.series.push_back(Ser(learned ? "policy embedding" : "layer average", {xs.front(), xs.back()}, {a, a}, "#d62728", true));
          lp.xrange = std::make_pair(double(xs.front()) - 0.5, double(xs.back()) + 0.5);
          if (lp.series.empty()) {
            lp.note = std::string("bACC undefined: ") +
                      UndefinedBaccWhy(d, pass ? splits.front().eval_unseen : splits.front().eval_seen);
          }
          f.panels.push_back(lp);
        }
        WriteFigure(f, path);
      });
  }

  // 4. latency
  pl.Publish(LatencyTable(libero, main_l));

  // 5. figures from the main runs
  for (Data* d : all) {
    const auto& rows = main_all.at(d->name);
    TradeoffFigure(pl, *d, rows);
    DynamicsFigure(pl, *d, rows.front());
    EpisodeStrips(pl, *d, rows.front(), d->suite == "vlabench" ? 1 : 2);
    pl.figures.Try("latent_" + d->name + ".png",
                   "Latent visualisation of " + d->name + ": every episode's step embeddings, PCA to 2-D, "
                   "coloured by the trajectory's label (left) and with failed episodes' steps before the "
                   "simulator's onset counted as nominal (right).",
                   [&](const std::string& path) {
                     WriteLatentFigure(ProjectLatents(d->eps), "Latent visualisation, " + d->Title(), path);
                   });
  }

  // 6. the closed loop: takeover on Hide-and-Seek's and the strongest baselines' alarms
  double closed_loop_seconds = 0;
  std::map<std::string, StagePlan> plans;  // a dataset whose stage cannot be planned fails below
  std::map<std::string, std::string> unplanned;
  for (Data* d : all) {
    try {
      plans.emplace(d->name, PlanClosedLoop(pl, *d, main_all.at(d->name), config.seed));
    } catch (const std::exception& e) {
      unplanned[d->name] = e.what();
    }
  }
  // under MPI: the episodes of the datasets' stages that are not stamped yet, over the ranks in
  // one batch; stages whose episodes fail over the ranks run on rank 0 below, which fails or
  // counts them as one process does (a failed stage is an error of the run, not its end)
  if (cluster::Active()) {
    std::vector<ClosedLoopConfig> spread;
    for (const auto& [name, sp] : plans)
      if (StampedStage(sp.c, sp.key).tables.empty()) spread.push_back(sp.c);
    try {
      RunClosedLoopOverRanks(spread);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fdbench: %s; running the closed loops' remaining episodes on rank 0\n", e.what());
    }
  }
  for (Data* d : all) {
    try {
      if (unplanned.count(d->name)) throw Error(unplanned.at(d->name));
      closed_loop_seconds += ClosedLoopStage(pl, *d, plans.at(d->name));
    } catch (const std::exception& e) {
      ++pl.runner.errors;
      std::fprintf(stderr, "fdbench: the closed loop on %s failed: %s\n", d->name.c_str(), e.what());
    }
  }

  // 7. report and provenance
  json prov = MakeProvenance("fdbench paper --preset " + p.name, config.seed, p.name);
  prov["split_seeds"] = p.seeds;
  prov["ablation_split_seeds"] = p.ablation_seeds;
  prov["policies"] = config.policies;
  prov["episodes_per_task"] = p.episodes_per_task;
  if (p.vlabench_episodes_per_task > 0) prov["vlabench_episodes_per_task"] = p.vlabench_episodes_per_task;
  prov["epochs"] = p.epochs;
  prov["ablation_epochs"] = p.ablation_epochs;
  prov["jobs"] = config.jobs;
  prov["errors"] = pl.runner.errors + pl.figures.errors;
  prov["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  prov["method_seconds"] = pl.runner.method_seconds;
  prov["closed_loop_seconds"] = closed_loop_seconds;
  prov["closed_loop_episodes_per_task"] = p.closed_loop_episodes;
  core::WriteFileAtomic((fs::path(config.results_dir) / "provenance.json").string(), prov.dump(2) + "\n");
  WriteReport(pl, prov, "fdbench: Hide-and-Seek and baselines on simulated VLA rollouts (preset " + p.name + ")",
              config.policies);

  PaperSummary s;
  s.tables = int(pl.tables.size());
  s.figures = pl.figures.written;
  s.errors = pl.runner.errors + pl.figures.errors;
  s.seconds = prov["wall_seconds"].get<double>();
  return s;
}

namespace {

// the dataset's folder name (its parent's for a trailing slash)
std::string DataName(const std::string& dir) {
  std::string name = fs::path(dir).filename().string();
  if (name.empty()) name = fs::path(dir).parent_path().filename().string();
  return name;
}

ProtocolConfig EvalProtocol(const core::Dataset& ds, const std::optional<ProtocolConfig>& given) {
  if (given) return *given;
  const auto spec = policies::ResolveSplit(ds, std::nullopt);
  ProtocolConfig pc;
  pc.seen_tasks = spec.seen;
  pc.unseen_tasks = spec.unseen;
  return pc;
}

// the outside methods' rows (every split evaluated by the same Evaluate as the built-in rows)
void AddOutsideRows(const Data& d, std::vector<OutsideMethod> outside, std::vector<VariantResult>& rows) {
  for (OutsideMethod& m : outside) {
    VariantResult v;
    v.label = m.name;
    v.method = "outside";
    for (size_t k = 0; k < m.sets.size(); ++k) {
      v.results.push_back(Evaluate(m.sets[k], d.eps, d.splits[k]));
      v.fallbacks += v.results.back().fallbacks;
      v.sets.push_back(std::move(m.sets[k]));
    }
    rows.push_back(std::move(v));
  }
}

// the tables of `fdbench eval`, in publishing order
std::vector<Table> EvalTables(Data& d, const std::map<std::string, std::vector<VariantResult>>& rows, const Preset& p,
                              const std::vector<std::string>& tuning) {
  std::vector<Data*> ds = {&d};
  return {StatsTable(ds),
          MainTable("eval_" + d.name, "Evaluation on " + d.name + " (" + d.policy + ")", ds, rows, p, tuning),
          FieldTable(ds, rows, p),
          RateIntervalTable(ds, rows, p),
          HorizonTable(ds, rows, p),
          PatienceTable(ds, rows, p)};
}

}  // namespace

PaperSummary RunEval(const EvalConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  if (config.data.empty()) throw Error("eval: --data DIR is required");
  if (config.jobs < 1) throw Error("eval: --jobs must be >= 1");
  const Preset& p = config.preset;
  const bool builtin = config.methods != std::vector<std::string>{"none"};
  if (!builtin && config.scores.empty()) throw Error("eval: --methods none leaves nothing to evaluate without --scores");
  if (!config.eval_data.empty() && !config.scores.empty()) throw Error("eval: --scores cannot be combined with --eval-data");
  if (!config.eval_data.empty() && !builtin) throw Error("eval: --eval-data needs built-in methods, not --methods none");
  for (const auto& m : config.methods)
    if (builtin && m != "hide-and-seek") baselines::FindMethod(m);  // unknown names fail before any work
  const core::DirLock lock(config.run_dir, "run folder");
  Pipeline pl(p, config.run_dir, config.results_dir, config.jobs, config.quiet);
  Data d;
  d.dir = config.data;
  d.hns_preset = config.hns_preset;
  d.name = DataName(config.data);
  LoadData(d, (fs::path(config.run_dir) / "cache").string(), config.jobs, config.quiet);
  d.ctx.checkpoint_seconds = config.checkpoint_seconds;
  d.splits = pl.Splits(d, p.seeds, EvalProtocol(d.rd.dataset, config.protocol));
  // outside methods' scores: read and checked before any fit
  std::vector<OutsideMethod> outside;
  for (const std::string& path : config.scores) outside.push_back(LoadOutsideScores(path, d.eps, d.splits, d.window));
  std::vector<Data*> ds = {&d};
  // --eval-data: the same tasks rolled out elsewhere, scored by what was fitted on --data
  Data e, x;
  if (!config.eval_data.empty()) {
    e.dir = config.eval_data;
    e.hns_preset = d.hns_preset;
    e.name = DataName(config.eval_data);
    LoadData(e, (fs::path(config.run_dir) / "cache").string(), config.jobs, config.quiet);
    const core::DatasetInfo &a = d.rd.dataset.info, &b = e.rd.dataset.info;
    if (a.embed_dim != b.embed_dim)
      throw Error("eval: " + e.dir + " has embeddings of dimension " + std::to_string(b.embed_dim) + ", " + d.dir +
                  " of " + std::to_string(a.embed_dim));
    if (a.tasks.size() != b.tasks.size())
      throw Error("eval: " + e.dir + " covers " + std::to_string(b.tasks.size()) + " tasks, " + d.dir + " " +
                  std::to_string(a.tasks.size()) + "; --eval-data must hold the same tasks");
    for (size_t k = 0; k < a.tasks.size(); ++k)
      if (a.tasks[k].name != b.tasks[k].name)
        throw Error("eval: task " + std::to_string(k) + " is '" + b.tasks[k].name + "' in " + e.dir + " but '" +
                    a.tasks[k].name + "' in " + d.dir + "; --eval-data must hold the same tasks in the same order");
    e.splits = pl.Splits(e, p.seeds, EvalProtocol(e.rd.dataset, config.protocol));
    x = ShiftData(d, e, (fs::path(config.run_dir) / "cache").string(), d.name + "-to-" + e.name);
    x.splits = ShiftSplits(x, d, e);
    ds = {&x};
  }
  Data& shown = *ds.front();
  std::map<std::string, std::vector<VariantResult>> rows;
  if (builtin) rows = pl.RunMain(ds, config.methods);
  AddOutsideRows(shown, std::move(outside), rows[shown.name]);  // none with --eval-data
  for (Table& t : EvalTables(shown, rows, p, pl.tuning_log)) pl.Publish(std::move(t));
  PaperSummary s;
  s.tables = int(pl.tables.size());
  s.errors = pl.runner.errors;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

std::vector<Split> EvalSplits(const core::Dataset& ds, const std::vector<const core::Episode*>& episodes, int seeds,
                              const std::optional<ProtocolConfig>& protocol) {
  if (seeds < 1) throw Error(ds.dir + ": split seeds: " + std::to_string(seeds) + ", must be >= 1");
  const ProtocolConfig pc = EvalProtocol(ds, protocol);
  std::vector<Split> out;
  for (uint64_t s : SplitSeeds(seeds)) out.push_back(MakeSplit(episodes, pc, s));
  return out;
}

std::string MethodDisplayName(const std::string& method) { return DisplayName(method); }

std::string DefaultHnsPreset(const core::DatasetInfo& info) { return HnsPresetFor(info.suite, info.policy); }

int EvalWindow(const core::DatasetInfo& info, const std::string& hns_preset) {
  return detector::HnsPreset(hns_preset.empty() ? DefaultHnsPreset(info) : hns_preset).window;
}

OutsideEvaluation EvaluateOutside(const core::Dataset& ds, const std::vector<const core::Episode*>& episodes,
                                  const std::vector<Split>& splits, std::vector<OutsideMethod> methods, const Preset& p,
                                  const std::string& hns_preset) {
  if (methods.empty()) throw Error(ds.dir + ": no method to evaluate");
  Data d;
  d.dir = ds.dir;
  d.name = DataName(ds.dir);
  d.hns_preset = hns_preset;
  d.eps = episodes;
  Describe(d, ds.info);
  d.splits = splits;
  std::map<std::string, std::vector<VariantResult>> rows;
  AddOutsideRows(d, std::move(methods), rows[d.name]);
  OutsideEvaluation out;
  for (const VariantResult& v : rows[d.name]) out.results.push_back(v.results);
  Preset shown = p;
  shown.seeds = int(splits.size());
  out.tables = EvalTables(d, rows, shown, {});
  return out;
}

}  // namespace fdb::bench
