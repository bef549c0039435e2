// The `fdbench` Python module (issue 19; docs/python.md): datasets as numpy, the protocol's
// splits, the thresholds and metrics, the whole protocol's rows for scores computed in Python,
// the streaming Monitor and Hide-and-Seek. Every function calls the C++ code the executable
// runs, so a number computed here is the number `fdbench` prints. fdb::Error becomes
// fdbench.Error (a ValueError) with fdbench's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "baselines/registry.h"
#include "bench/experiment.h"
#include "bench/paper.h"
#include "bench/protocol.h"
#include "bench/score_files.h"
#include "bench/table.h"
#include "core/dataset.h"
#include "core/error.h"
#include "detector/conformal.h"
#include "detector/field_metrics.h"
#include "detector/hide_and_seek.h"
#include "detector/metrics.h"
#include "detector/monitor.h"
#include "detector/scorer.h"
#include "fdb_git_version.h"
#include "policies/replay/replay.h"

namespace py = pybind11;
using namespace fdb;
using nlohmann::json;

namespace {

// ---- conversions -----------------------------------------------------------------------------

py::object ToPython(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

json FromPython(const py::handle& o) {
  return json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

// A numpy view of memory owned by `owner` (kept alive by the array's base capsule): no copy.
template <typename T, typename Owner>
py::array View(const std::shared_ptr<Owner>& owner, const T* data, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(T);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  auto* keep = new std::shared_ptr<Owner>(owner);
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Owner>*>(p); });
  py::array a(py::dtype::of<T>(), shape, strides, data, base);
  // read-only: the arrays mirror files on disk; a caller who wants to edit copies
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <typename Owner>
py::array MatrixView(const std::shared_ptr<Owner>& owner, const core::MatrixF& m) {
  return View<float>(owner, m.data(), {py::ssize_t(m.rows()), py::ssize_t(m.cols())});
}

template <typename Owner>
py::array TensorView(const std::shared_ptr<Owner>& owner, const core::TensorF& t) {
  return View<float>(owner, t.data.data(), std::vector<py::ssize_t>(t.shape.begin(), t.shape.end()));
}

// One curve from a 1-D array-like (copied to float32, checked finite by the callee).
std::vector<float> Curve(const py::handle& o, const std::string& where) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw Error(where + ": not a numeric array");
  if (a.ndim() != 1) throw Error(where + ": a curve is 1-D (one score per window), got " + std::to_string(a.ndim()) + "-D");
  return std::vector<float>(a.data(), a.data() + a.size());
}

// Curves from a list of 1-D arrays or a 2-D array (one row per curve).
std::vector<std::vector<float>> Curves(const py::handle& o, const std::string& what) {
  std::vector<std::vector<float>> out;
  if (py::isinstance<py::array>(o) && py::reinterpret_borrow<py::array>(o).ndim() == 2) {
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
    for (py::ssize_t i = 0; i < a.shape(0); ++i) out.emplace_back(a.data(i, 0), a.data(i, 0) + a.shape(1));
    return out;
  }
  if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o))
    throw Error(what + ": a list of 1-D score arrays or a 2-D array");
  size_t i = 0;
  for (const py::handle& c : o) out.push_back(Curve(c, what + "[" + std::to_string(i++) + "]"));
  return out;
}

detector::SmallCalibration ParseSmall(const std::string& s) {
  if (s == "throw") return detector::SmallCalibration::kThrow;
  if (s == "never-alarm") return detector::SmallCalibration::kNeverAlarm;
  if (s == "largest") return detector::SmallCalibration::kLargest;
  throw Error("small: '" + s + "' (throw, never-alarm, largest)");
}

py::dict MetricsDict(const detector::Metrics& m) {
  py::dict d;
  d["tpr"] = m.tpr, d["tnr"] = m.tnr, d["bacc"] = m.bacc, d["wacc"] = m.wacc, d["twa"] = m.twa;
  d["detection_time"] = m.detection_time, d["detection_time_all"] = m.detection_time_all, d["lag"] = m.lag;
  d["positives"] = m.positives, d["negatives"] = m.negatives, d["true_positives"] = m.true_positives;
  d["true_negatives"] = m.true_negatives, d["lag_count"] = m.lag_count;
  return d;
}

py::dict IntervalDict(const detector::Interval& i) {
  py::dict d;
  d["low"] = i.low, d["high"] = i.high;
  return d;
}

py::dict FieldDict(const bench::FieldResult& f) {
  py::dict d, tf, fa;
  tf["auroc"] = f.threshold_free.auroc, tf["pr_auc"] = f.threshold_free.pr_auc;
  tf["horizon_auroc"] = f.threshold_free.horizon_auroc;
  tf["horizons"] = detector::kHorizons;
  d["threshold_free"] = tf;
  d["tpr_ci"] = IntervalDict(f.tpr_ci), d["tnr_ci"] = IntervalDict(f.tnr_ci), d["bacc_ci"] = IntervalDict(f.bacc_ci);
  fa["mean"] = f.false_alarms.mean, fa["sd"] = f.false_alarms.sd, fa["n"] = f.false_alarms.n;
  d["false_alarm_time"] = fa;
  return d;
}

// ---- datasets --------------------------------------------------------------------------------

// An opened dataset: the manifest; episodes are read from disk when asked for.
struct PyDataset {
  std::shared_ptr<core::Dataset> ds;
  // manifest-only episodes (labels, lengths, onsets) for the protocol's functions
  std::vector<core::Episode> shells;
  std::vector<const core::Episode*> Pointers() const {
    std::vector<const core::Episode*> p;
    for (const auto& e : shells) p.push_back(&e);
    return p;
  }
  size_t IndexOf(int id) const {
    for (size_t i = 0; i < ds->metas.size(); ++i)
      if (ds->metas[i].id == id) return i;
    throw Error(ds->dir + ": no episode with id " + std::to_string(id));
  }
};

PyDataset LoadDataset(const std::string& dir) {
  PyDataset p;
  p.ds = std::make_shared<core::Dataset>(core::OpenDataset(dir));
  for (const auto& m : p.ds->metas) {
    core::Episode e;
    e.id = m.id, e.task = m.task, e.seed = m.seed, e.success = m.success, e.length = m.length;
    e.onset_step = m.onset_step, e.failure_type = m.failure_type, e.instruction = m.instruction;
    p.shells.push_back(std::move(e));
  }
  return p;
}

// One loaded episode: its labels as attributes, its arrays as read-only numpy views.
struct PyEpisode {
  std::shared_ptr<core::Episode> e;
};

py::object OptionalMatrix(const std::shared_ptr<core::Episode>& e, const std::optional<core::MatrixF>& m) {
  if (!m) return py::none();
  return MatrixView(e, *m);
}

// ---- splits and evaluation -------------------------------------------------------------------

std::optional<bench::ProtocolConfig> Protocol(std::optional<int> seen, std::optional<int> unseen) {
  if (seen.has_value() != unseen.has_value()) throw Error("splits: give both seen and unseen, or neither");
  if (!seen) return std::nullopt;
  bench::ProtocolConfig pc;
  pc.seen_tasks = *seen;
  pc.unseen_tasks = *unseen;
  return pc;
}

// Curves in dataset order from a list (None for an episode without scores) or a dict
// {episode id: curve}.
std::vector<std::vector<float>> EpisodeCurves(const PyDataset& d, const py::handle& o, const std::string& where) {
  const size_t n = d.ds->metas.size();
  std::vector<std::vector<float>> out(n);
  if (py::isinstance<py::dict>(o)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(o)) {
      const int id = k.cast<int>();
      const size_t i = d.IndexOf(id);
      if (!v.is_none()) out[i] = Curve(v, where + "[episode " + std::to_string(id) + "]");
    }
    return out;
  }
  if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o))
    throw Error(where + ": one curve per episode, as a list in dataset order or a dict {episode id: curve}");
  const auto seq = py::reinterpret_borrow<py::sequence>(o);
  if (seq.size() != n)
    throw Error(where + ": " + std::to_string(seq.size()) + " curves, the dataset has " + std::to_string(n) +
                " episodes (a list is in dataset order; a dict maps episode ids)");
  for (size_t i = 0; i < n; ++i)
    if (!seq[i].is_none()) out[i] = Curve(seq[i], where + "[" + std::to_string(i) + "] (episode " + std::to_string(d.ds->metas[i].id) + ")");
  return out;
}

py::dict Evaluate(const PyDataset& d, const py::object& scores, const std::string& name, std::optional<int> window,
                  bool per_seed, const std::string& preset, std::optional<int> seeds, std::optional<int> seen,
                  std::optional<int> unseen, const std::string& hns_preset) {
  const std::string where = "evaluate(" + name + ")";
  bench::Preset p = bench::GetPreset(preset);
  std::vector<std::vector<std::vector<float>>> curves;
  if (per_seed) {
    if (!py::isinstance<py::sequence>(scores)) throw Error(where + ": per_seed: a list with one score set per split seed");
    size_t k = 0;
    for (const py::handle& s : scores) curves.push_back(EpisodeCurves(d, s, where + " seed " + std::to_string(k++)));
    if (seeds && *seeds != int(curves.size()))
      throw Error(where + ": seeds " + std::to_string(*seeds) + ", but score sets for " + std::to_string(curves.size()) + " split seeds");
    if (curves.empty()) throw Error(where + ": per_seed: no score sets");
    p.seeds = int(curves.size());
  } else {
    curves.push_back(EpisodeCurves(d, scores, where));
    if (seeds) p.seeds = *seeds;
  }
  const auto eps = d.Pointers();
  const int w = window ? *window : bench::EvalWindow(d.ds->info, hns_preset);
  bench::OutsideEvaluation r;
  std::vector<bench::Split> splits;
  {
    py::gil_scoped_release release;
    splits = bench::EvalSplits(*d.ds, eps, p.seeds, Protocol(seen, unseen));
    std::vector<bench::OutsideMethod> methods = {bench::OutsideFromCurves(name, w, curves, eps, splits, where)};
    r = bench::EvaluateOutside(*d.ds, eps, splits, std::move(methods), p, hns_preset);
  }
  py::list per_split;
  const std::pair<const char*, double detector::Metrics::*> summarized[] = {
      {"bacc", &detector::Metrics::bacc}, {"wacc", &detector::Metrics::wacc}, {"twa", &detector::Metrics::twa},
      {"tpr", &detector::Metrics::tpr},   {"tnr", &detector::Metrics::tnr},
      {"detection_time", &detector::Metrics::detection_time}, {"lag", &detector::Metrics::lag}};
  std::map<std::string, std::map<std::string, std::vector<double>>> pooled;
  for (size_t k = 0; k < splits.size(); ++k) {
    const bench::SplitResult& x = r.results[0][k];
    py::dict s;
    s["seed"] = splits[k].seed;
    s["seen"] = MetricsDict(x.seen);
    s["unseen"] = MetricsDict(x.unseen);
    s["seen_field"] = FieldDict(x.seen_field);
    s["unseen_field"] = FieldDict(x.unseen_field);
    s["fallbacks"] = x.fallbacks;
    per_split.append(s);
    for (const auto& [name, member] : summarized) {
      pooled["seen"][name].push_back(x.seen.*member);
      pooled["unseen"][name].push_back(x.unseen.*member);
    }
  }
  py::dict summary;
  for (const auto& [pass, byname] : pooled) {
    py::dict s;
    for (const auto& [n, v] : byname) {
      const bench::MeanSd m = bench::Summarize(v);
      py::dict e;
      e["mean"] = m.mean, e["sd"] = m.sd, e["n"] = m.n;
      s[py::str(n)] = e;
    }
    summary[py::str(pass)] = s;
  }
  py::list tables;
  for (const bench::Table& t : r.tables) tables.append(ToPython(bench::ToJson(t)));
  py::dict out;
  out["name"] = name;
  out["window"] = w;
  out["splits"] = per_split;
  out["summary"] = summary;
  out["tables"] = tables;
  return out;
}

// The outside method's ScoreSet on one split (for the protocol's bands).
bench::ScoreSet SetOf(const PyDataset& d, const py::object& scores, const bench::Split& split, int window) {
  const auto eps = d.Pointers();
  bench::OutsideMethod m = bench::OutsideFromCurves("bands", window, {EpisodeCurves(d, scores, "bands: scores")}, eps, {split}, "bands");
  return std::move(m.sets.front());
}

// A built-in method fitted on one split's training episodes, every episode scored (no cache).
std::vector<std::vector<float>> ScoreBuiltin(const PyDataset& d, const std::string& method, uint64_t seed,
                                             const py::object& config, std::optional<int> window, int threads,
                                             std::optional<int> seen, std::optional<int> unseen) {
  json c = config.is_none() ? json(nullptr) : FromPython(config);
  if (method == "hide-and-seek" && c.is_null()) c = detector::ToJson(detector::HnsPreset(bench::DefaultHnsPreset(d.ds->info)));
  if (method != "hide-and-seek") baselines::FindMethod(method);  // unknown names: fdb::Error
  py::gil_scoped_release release;
  policies::ReplayOptions ro;
  ro.threads = threads;
  const policies::ReplayData rd = policies::LoadReplay(d.ds->dir, ro);
  const auto eps = rd.Pointers();
  const auto splits = bench::EvalSplits(rd.dataset, eps, int(seed) + 1, Protocol(seen, unseen));
  bench::RunContext ctx;
  ctx.dataset_key = bench::DatasetKey(eps, rd.dataset.info.suite, rd.dataset.info.policy);
  ctx.window = window ? *window : bench::EvalWindow(rd.dataset.info);
  ctx.threads = threads;
  bench::ScoreSet s = bench::RunMethod({method, method, c, -1}, eps, splits.back(), ctx);
  if (!s.skipped.empty()) throw Error(method + " does not apply to " + d.ds->dir + ": " + s.skipped);
  if (!s.error.empty()) throw Error(method + " on " + d.ds->dir + ": " + s.error);
  return s.curves;
}

// ---- Hide-and-Seek from arrays ---------------------------------------------------------------

// Episodes holding only what a detector reads: embeddings and the label.
std::vector<core::Episode> Sequences(const py::handle& seqs, const std::vector<bool>& failed, const std::string& where) {
  if (!py::isinstance<py::sequence>(seqs) || py::isinstance<py::str>(seqs)) throw Error(where + ": a list of [T, d] embedding arrays");
  const auto seq = py::reinterpret_borrow<py::sequence>(seqs);
  if (!failed.empty() && failed.size() != seq.size())
    throw Error(where + ": " + std::to_string(seq.size()) + " sequences, " + std::to_string(failed.size()) + " labels");
  std::vector<core::Episode> out;
  for (size_t i = 0; i < seq.size(); ++i) {
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(seq[i]);
    const std::string w = where + "[" + std::to_string(i) + "]";
    if (!a || a.ndim() != 2) throw Error(w + ": expected a [T, d] float array");
    core::Episode e;
    e.id = int(i);
    e.length = int(a.shape(0));
    e.success = failed.empty() ? true : !failed[i];
    e.embeddings = core::MatrixF(a.shape(0), a.shape(1));
    std::copy(a.data(), a.data() + a.size(), e.embeddings.data());
    for (py::ssize_t k = 0; k < a.size(); ++k)
      if (!std::isfinite(a.data()[k])) throw Error(w + ": a value is not finite");
    if (!out.empty() && e.embeddings.cols() != out.front().embeddings.cols())
      throw Error(w + ": width " + std::to_string(e.embeddings.cols()) + ", the first sequence's is " +
                  std::to_string(out.front().embeddings.cols()));
    out.push_back(std::move(e));
  }
  return out;
}

detector::HnsConfig ConfigFrom(const py::object& config) {
  if (config.is_none()) return detector::HnsConfig{};
  if (py::isinstance<py::str>(config)) return detector::HnsPreset(config.cast<std::string>());
  return detector::HnsConfigFromJson(FromPython(config));
}

struct PyHns {
  std::shared_ptr<detector::HideAndSeek> h;
  std::optional<detector::Band> band;  // from a loaded file
};

}  // namespace

PYBIND11_MODULE(fdbench, m) {
  m.doc() =
      "fdbench: failure detection for vision-language-action policies (docs/python.md).\n"
      "Datasets as numpy, the protocol's splits, thresholds and metrics, the full protocol's rows\n"
      "for scores computed in Python, the streaming Monitor and Hide-and-Seek: the C++ code\n"
      "`fdbench` runs, so the numbers agree with its tables.";
  m.attr("__version__") = std::string(FDB_VERSION) + "+" + FDB_GIT_HASH;
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  // ---- datasets ----
  py::class_<PyEpisode>(m, "Episode", "One episode's labels and arrays (read-only numpy views, no copy).")
      .def_property_readonly("id", [](const PyEpisode& e) { return e.e->id; })
      .def_property_readonly("task", [](const PyEpisode& e) { return e.e->task; })
      .def_property_readonly("seed", [](const PyEpisode& e) { return e.e->seed; })
      .def_property_readonly("success", [](const PyEpisode& e) { return e.e->success; })
      .def_property_readonly("length", [](const PyEpisode& e) { return e.e->length; })
      .def_property_readonly("onset_step", [](const PyEpisode& e) { return e.e->onset_step; })
      .def_property_readonly("failure_type", [](const PyEpisode& e) { return std::string(core::FailureTypeName(e.e->failure_type)); })
      .def_property_readonly("instruction", [](const PyEpisode& e) { return e.e->instruction; })
      .def_property_readonly("embeddings", [](const PyEpisode& e) { return MatrixView(e.e, e.e->embeddings); }, "float32 [T, d]")
      .def_property_readonly("actions", [](const PyEpisode& e) { return MatrixView(e.e, e.e->actions); }, "float32 [T, A]")
      .def_property_readonly("layers", [](const PyEpisode& e) -> py::object {
        return e.e->layers ? py::object(TensorView(e.e, *e.e->layers)) : py::none(); }, "float32 [T, L, d] or None")
      .def_property_readonly("samples", [](const PyEpisode& e) -> py::object {
        return e.e->samples ? py::object(TensorView(e.e, *e.e->samples)) : py::none(); }, "float32 [M, N, H, A] or None")
      .def_property_readonly("inference_steps", [](const PyEpisode& e) -> py::object {
        if (!e.e->samples) return py::none();
        return View<int32_t>(e.e, e.e->inference_steps.data(), {py::ssize_t(e.e->inference_steps.size())}); }, "int32 [M] or None")
      .def_property_readonly("token_prob", [](const PyEpisode& e) { return OptionalMatrix(e.e, e.e->token_prob); }, "float32 [T, K] or None")
      .def_property_readonly("token_entropy", [](const PyEpisode& e) { return OptionalMatrix(e.e, e.e->token_entropy); }, "float32 [T, K] or None")
      .def_property_readonly("sample_stats", [](const PyEpisode& e) -> py::object {
        if (!e.e->sample_stats) return py::none();
        py::dict d;
        d["names"] = e.e->sample_stats->names;
        d["values"] = MatrixView(e.e, e.e->sample_stats->values);
        return d; }, "{'names': [...], 'values': float32 [T, S]} or None")
      .def_property_readonly("proprio", [](const PyEpisode& e) { return OptionalMatrix(e.e, e.e->proprio); }, "float32 [T, P] or None")
      .def_property_readonly("images", [](const PyEpisode& e) -> py::object {
        if (!e.e->images) return py::none();
        return View<uint8_t>(e.e, e.e->images->data.data(), std::vector<py::ssize_t>(e.e->images->shape.begin(), e.e->images->shape.end())); },
        "uint8 [T, V, H, W, 3] or None")
      .def("__repr__", [](const PyEpisode& e) {
        return "<fdbench.Episode id " + std::to_string(e.e->id) + ", task " + std::to_string(e.e->task) + ", " +
               (e.e->success ? "success" : "failure") + ", " + std::to_string(e.e->length) + " steps>"; });

  py::class_<PyDataset>(m, "Dataset",
                        "A dataset folder (docs/rollout-format.md), opened and validated. The manifest is in memory;\n"
                        "an episode's arrays are read from disk when it is indexed (ds[i] by position, ds.episode(id)).")
      .def_property_readonly("dir", [](const PyDataset& d) { return d.ds->dir; })
      .def_property_readonly("info", [](const PyDataset& d) { return ToPython(core::InfoToJson(d.ds->info)); },
                             "dataset.json without the episodes, as a dict")
      .def_property_readonly("episodes", [](const PyDataset& d) {
        py::list l;
        for (const auto& m : d.ds->metas) l.append(ToPython(core::MetaToJson(m)));
        return l; }, "the manifest's episode entries (dicts), in dataset order")
      .def_property_readonly("ids", [](const PyDataset& d) {
        std::vector<int> ids;
        for (const auto& m : d.ds->metas) ids.push_back(m.id);
        return ids; })
      .def_property_readonly("labels", [](const PyDataset& d) {
        std::vector<bool> s;
        for (const auto& m : d.ds->metas) s.push_back(m.success);
        return s; }, "success per episode, in dataset order")
      .def("__len__", [](const PyDataset& d) { return d.ds->metas.size(); })
      .def("__getitem__", [](const PyDataset& d, py::ssize_t i) {
        const py::ssize_t n = py::ssize_t(d.ds->metas.size());
        if (i < 0) i += n;
        if (i < 0 || i >= n) throw py::index_error("episode position " + std::to_string(i) + " of " + std::to_string(n));
        py::gil_scoped_release release;
        return PyEpisode{std::make_shared<core::Episode>(core::LoadEpisode(*d.ds, d.ds->metas[size_t(i)]))}; },
        "the episode at position i, loaded and validated now")
      .def("episode", [](const PyDataset& d, int id) {
        const size_t i = d.IndexOf(id);
        py::gil_scoped_release release;
        return PyEpisode{std::make_shared<core::Episode>(core::LoadEpisode(*d.ds, d.ds->metas[i]))}; },
        py::arg("id"), "the episode with this id, loaded and validated now")
      .def("__repr__", [](const PyDataset& d) {
        return "<fdbench.Dataset " + d.ds->dir + ": " + d.ds->info.suite + " / " + d.ds->info.policy + ", " +
               std::to_string(d.ds->metas.size()) + " episodes>"; });

  m.def("load_dataset", &LoadDataset, py::arg("dir"),
        "Opens a dataset folder: the manifest and every field are checked now (fdbench.Error names the\n"
        "file and the field); each episode's arrays are read when it is indexed.");

  m.def("splits", [](const PyDataset& d, uint64_t seed, std::optional<int> seen, std::optional<int> unseen) {
        const auto eps = d.Pointers();
        const auto splits = bench::EvalSplits(*d.ds, eps, int(seed) + 1, Protocol(seen, unseen));
        return ToPython(splits.back().ToJson(eps)); },
        py::arg("dataset"), py::arg("seed"), py::arg("seen") = py::none(), py::arg("unseen") = py::none(),
        "The protocol's split for one split seed, as `fdbench paper` / `eval` make it: a dict with\n"
        "seen_tasks, unseen_tasks and the episode ids of train, calib, eval_seen and eval_unseen.\n"
        "seen / unseen: the task counts (default 7 and 3 of 10 tasks).");

  m.def("bands", [](const PyDataset& d, const py::object& scores, uint64_t seed, double alpha, std::optional<int> window,
                    std::optional<int> seen, std::optional<int> unseen) {
        const auto eps = d.Pointers();
        const auto splits = bench::EvalSplits(*d.ds, eps, int(seed) + 1, Protocol(seen, unseen));
        const int w = window ? *window : bench::EvalWindow(d.ds->info);
        const bench::ScoreSet s = SetOf(d, scores, splits.back(), w);
        py::dict out;
        bench::EvalOptions eo;
        out["seen"] = bench::FitBand(s, eps, splits.back(), false, alpha, eo);
        out["unseen"] = bench::FitBand(s, eps, splits.back(), true, alpha, eo);
        return out; },
        py::arg("dataset"), py::arg("scores"), py::arg("seed"), py::arg("alpha"), py::arg("window") = py::none(),
        py::arg("seen") = py::none(), py::arg("unseen") = py::none(),
        "The functional bands the protocol fits for one split seed and alpha: {'seen': band from the\n"
        "calibration successes, 'unseen': band from the eval-seen successes} (scores as in evaluate).");

  m.def("score_builtin", &ScoreBuiltin, py::arg("dataset"), py::arg("method"), py::arg("seed"), py::arg("config") = py::none(),
        py::arg("window") = py::none(), py::arg("threads") = 1, py::arg("seen") = py::none(), py::arg("unseen") = py::none(),
        "A built-in method ('hide-and-seek' or a baseline: mahalanobis, knn, rnd, safe-mlp, ...) fitted on\n"
        "the training episodes of split `seed` and run on every episode: a list of curves in dataset\n"
        "order, as `fdbench eval` scores them (config None: the method's defaults; Hide-and-Seek: the\n"
        "dataset's preset with its full epochs). Loads every episode into memory.");

  m.def("default_window", [](const PyDataset& d, const std::string& hns_preset) { return bench::EvalWindow(d.ds->info, hns_preset); },
        py::arg("dataset"), py::arg("hns_preset") = "",
        "Steps per window that every method scores on this dataset (Hide-and-Seek's preset for its policy).");

  m.def("num_windows", &detector::NumWindows, py::arg("length"), py::arg("window"), "ceil(length / window)");

  // ---- thresholds ----
  py::class_<detector::Band>(m, "Band", "A threshold band u_t = mu_t + h sigma_t (detector/conformal.h).")
      .def_readonly("method", &detector::Band::method)
      .def_readonly("alpha", &detector::Band::alpha)
      .def_property_readonly("mu", [](const detector::Band& b) { return py::array_t<float>(b.mu.size(), b.mu.data()); })
      .def_property_readonly("sigma", [](const detector::Band& b) { return py::array_t<float>(b.sigma.size(), b.sigma.data()); })
      .def_readonly("h", &detector::Band::h)
      .def_readonly("warning", &detector::Band::warning)
      .def("upper", [](const detector::Band& b, size_t t) { return b.upper(t); }, py::arg("t"), "u_t at window t")
      .def("upper_curve", [](const detector::Band& b, size_t n) {
        py::array_t<double> a(n);
        for (size_t t = 0; t < n; ++t) a.mutable_data()[t] = b.upper(t);
        return a; }, py::arg("n"), "u_0 .. u_{n-1}")
      .def("to_dict", [](const detector::Band& b) { return ToPython(detector::BandToJson(b)); })
      .def_static("from_dict", [](const py::object& o) { return detector::BandFromJson(FromPython(o)); })
      .def("__repr__", [](const detector::Band& b) {
        return "<fdbench.Band " + b.method + ", alpha " + std::to_string(b.alpha) + ", h " + std::to_string(b.h) + ">"; });

  m.def("functional_band", [](const py::object& curves, double alpha, uint64_t seed, double split, const std::string& small) {
        detector::BandOptions o;
        o.seed = seed, o.split = split, o.small = ParseSmall(small);
        return detector::FitFunctionalBand(Curves(curves, "functional_band: curves"), alpha, o); },
        py::arg("curves"), py::arg("alpha"), py::arg("seed") = 0, py::arg("split") = 0.3, py::arg("small") = "throw",
        "Functional conformal band from calibration successes' curves (list of 1-D arrays).\n"
        "small: what to do when the set is too small for alpha: 'throw', 'never-alarm', 'largest'.");
  m.def("split_conformal", [](const py::object& curves, double alpha, const std::string& small) {
        return detector::FitSplitConformal(Curves(curves, "split_conformal: curves"), alpha, ParseSmall(small)); },
        py::arg("curves"), py::arg("alpha"), py::arg("small") = "throw",
        "Split conformal: one threshold, the conformal quantile of the curves' maxima.");
  m.def("fixed", &detector::FixedBand, py::arg("threshold"), "A fixed threshold (alarm when s_t >= threshold).");

  // ---- alarms and metrics ----
  m.def("alarms", [](const py::object& curves, const detector::Band& band, int patience) {
        const auto cs = Curves(curves, "alarms: curves");
        std::vector<int> out;
        for (const auto& c : cs) out.push_back(detector::FirstAlarm(c, band, patience));
        return out; },
        py::arg("curves"), py::arg("band"), py::arg("patience") = 1,
        "First alarm window of each curve (-1: none). patience k: k consecutive exceedances.");
  m.def("metrics", [](const py::object& curves, const std::vector<bool>& failed, const detector::Band& band,
                      std::vector<int> onset_windows, int patience) {
        return MetricsDict(detector::Evaluate(Curves(curves, "metrics: curves"), failed, band, onset_windows, patience)); },
        py::arg("curves"), py::arg("failed"), py::arg("band"), py::arg("onset_windows") = std::vector<int>{},
        py::arg("patience") = 1,
        "TPR, TNR, bACC, wACC, TWA, detection time and lag of curves under a band. failed[i]: episode i\n"
        "failed (failures are the positives); onset_windows: each failure's onset window, -1 unknown.");
  m.def("auroc", &detector::Auroc, py::arg("positives"), py::arg("negatives"),
        "ROC-AUC of the positives' (failures') scores against the negatives', ties one half\n"
        "(= Mann-Whitney U / (n+ n-)); NaN when a class is empty.");
  m.def("average_precision", &detector::AveragePrecision, py::arg("positives"), py::arg("negatives"),
        "PR-AUC as average precision (step-wise, tied scores one threshold); NaN without positives.");

  m.def("evaluate", &Evaluate, py::arg("dataset"), py::arg("scores"), py::arg("name"), py::arg("window") = py::none(),
        py::arg("per_seed") = false, py::arg("preset") = "quick", py::arg("seeds") = py::none(),
        py::arg("seen") = py::none(), py::arg("unseen") = py::none(), py::arg("hns_preset") = "",
        "The full protocol for one outside method, as `fdbench eval --methods none --scores FILE`\n"
        "computes it. scores: one causal curve per episode (one score per window of `window` steps,\n"
        "default fdbench.default_window), as a list in dataset order (None for a training episode the\n"
        "method needs no score for) or a dict {episode id: curve}; with per_seed=True a list of such,\n"
        "one per split seed 0, 1, ... (a method trained on each split's train set). Without per_seed\n"
        "the preset's split seeds (quick: 1, full: 3) or `seeds`.\n"
        "Returns {'name', 'window', 'splits': [{'seed', 'seen', 'unseen', 'seen_field', 'unseen_field',\n"
        "'fallbacks'}], 'summary': {'seen'|'unseen': {metric: {'mean', 'sd', 'n'}}}, 'tables': [the\n"
        "tables' JSON, as results/tables/*.json]}.");

  // ---- the streaming monitor ----
  py::class_<detector::Monitor>(m, "Monitor",
                                "The streaming runtime monitor of a saved Hide-and-Seek detector with its band: one\n"
                                "step() per environment step.")
      .def(py::init([](const std::string& path) { return detector::Monitor::Load(path); }), py::arg("detector_file"))
      .def("step", [](detector::Monitor& mon, const py::array_t<float, py::array::c_style | py::array::forcecast>& x) {
        if (x.ndim() != 1) throw Error("Monitor.step: embedding: a 1-D array of " + std::to_string(mon.input_dim()) + " values");
        const detector::MonitorOutput o = mon.Step(std::span<const float>(x.data(), size_t(x.size())));
        py::dict d;
        d["score"] = o.score, d["threshold"] = o.threshold, d["alarm"] = o.alarm;
        d["window_index"] = o.window_index, d["updated"] = o.updated;
        return d; }, py::arg("embedding"), "One step: {'score', 'threshold', 'alarm', 'window_index', 'updated'}.")
      .def("finish", [](detector::Monitor& mon) {
        const detector::MonitorOutput o = mon.Finish();
        py::dict d;
        d["score"] = o.score, d["threshold"] = o.threshold, d["alarm"] = o.alarm;
        d["window_index"] = o.window_index, d["updated"] = o.updated;
        return d; }, "Scores a trailing partial window at the end of an episode.")
      .def("reset", &detector::Monitor::Reset, "Start a new episode.")
      .def_property_readonly("alarmed", &detector::Monitor::alarmed)
      .def_property_readonly("first_alarm_window", &detector::Monitor::first_alarm_window)
      .def_property_readonly("input_dim", &detector::Monitor::input_dim)
      .def_property_readonly("window", &detector::Monitor::window);

  // ---- Hide-and-Seek ----
  py::class_<PyHns>(m, "HideAndSeek",
                    "Hide-and-Seek (the paper's detector). config: None (the paper's defaults), a preset name\n"
                    "('default', 'openvla-libero', 'pi0-libero', 'pi05-vlabench', 'real-robot') or a dict of\n"
                    "HnsConfig fields (docs/detector.md).")
      .def(py::init([](const py::object& config) { return PyHns{std::make_shared<detector::HideAndSeek>(ConfigFrom(config)), {}}; }),
           py::arg("config") = py::none())
      .def("fit", [](PyHns& h, const py::object& sequences, const std::vector<bool>& failed, int window, uint64_t seed,
                     int threads) {
        auto eps = Sequences(sequences, failed, "HideAndSeek.fit: sequences");
        if (failed.empty()) throw Error("HideAndSeek.fit: failed: one label per sequence");
        std::vector<const core::Episode*> ptr;
        for (const auto& e : eps) ptr.push_back(&e);
        detector::FitOptions o;
        o.window = window, o.seed = seed, o.threads = threads;
        py::gil_scoped_release release;
        h.h->Fit(ptr, o);
        h.band.reset(); },
        py::arg("sequences"), py::arg("failed"), py::arg("window") = 1, py::arg("seed") = 0, py::arg("threads") = 1,
        "Trains on per-step embedding sequences ([T, d] arrays) with trajectory labels (failed[i]).\n"
        "window 1 uses the config's pooling window. Same seed, same bits, whatever `threads`.")
      .def("score", [](const PyHns& h, const py::array_t<float, py::array::c_style | py::array::forcecast>& x) {
        if (!h.h->fitted()) throw Error("HideAndSeek.score: not fitted");
        py::list l;
        l.append(x);
        auto eps = Sequences(l, {}, "HideAndSeek.score: embeddings");
        const auto s = h.h->Score(eps[0]);
        return py::array_t<float>(s.size(), s.data()); }, py::arg("embeddings"),
        "One causal score per window of a [T, d] embedding sequence.")
      .def("save", [](const PyHns& h, const std::string& path, const std::optional<detector::Band>& band) { h.h->Save(path, band); },
           py::arg("path"), py::arg("band") = py::none(), "Saves the detector (with a band, for fdbench.Monitor).")
      .def_static("load", [](const std::string& path) {
        auto l = detector::HideAndSeek::Load(path);
        return PyHns{std::shared_ptr<detector::HideAndSeek>(std::move(l.detector)), l.band}; }, py::arg("path"))
      .def_property_readonly("band", [](const PyHns& h) { return h.band; }, "the band saved with a loaded detector, or None")
      .def_property_readonly("window", [](const PyHns& h) { return h.h->window(); })
      .def_property_readonly("input_dim", [](const PyHns& h) { return h.h->input_dim(); })
      .def_property_readonly("fitted", [](const PyHns& h) { return h.h->fitted(); })
      .def_property_readonly("config", [](const PyHns& h) { return ToPython(detector::ToJson(h.h->config())); })
      .def_property_readonly("epoch_loss", [](const PyHns& h) { return h.h->stats().epoch_loss; });
}
