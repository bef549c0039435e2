#include "core/dataset.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>

#include "core/dir_lock.h"
#include "core/error.h"
#include "core/files.h"
#include "core/npy.h"

namespace fdb::core {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kManifest = "dataset.json";
constexpr const char* kTmpPrefix = ".tmp_";

std::string ShapeStr(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string Join(const fs::path& dir, const std::string& name) { return (dir / name).string(); }

// --- manifest fields: one accessor per JSON type, each failing with file and field ---

class Fields {
 public:
  Fields(const json& j, std::string file, std::string where,
         std::initializer_list<const char*> keys)
      : j_(j), file_(std::move(file)), where_(std::move(where)) {
    if (!j.is_object()) {
      throw Error(file_ + ": " + (where_.empty() ? "top level" : where_) +
                  ": must be an object, got " + j.type_name());
    }
    // unknown keys are errors: a typo must not silently drop a field
    for (const auto& item : j.items()) {
      const std::string& key = item.key();  // not a structured binding: lambdas capture it (clang 14)
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return key == k; }) ==
          keys.end()) {
        Fail(key, "unknown key");
      }
    }
  }

  std::string Field(const std::string& key) const {
    return where_.empty() ? key : where_ + "." + key;
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(file_ + ": " + Field(key) + ": " + what);
  }
  bool Has(const std::string& key) const { return j_.contains(key); }
  const json& Get(const std::string& key) const {
    auto it = j_.find(key);
    if (it == j_.end()) Fail(key, "missing field");
    return *it;
  }
  int Int(const std::string& key, int64_t lo = INT_MIN, int64_t hi = INT_MAX) const {
    const json& v = Get(key);
    return CheckInt(key, v, lo, hi);
  }
  std::optional<int> OptInt(const std::string& key) const {
    const json& v = Get(key);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number_integer()) {
      Fail(key, std::string("must be an integer or null, got ") + v.type_name());
    }
    return CheckInt(key, v, INT_MIN, INT_MAX);
  }
  uint64_t U64(const std::string& key) const {
    const json& v = Get(key);
    if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned())) {
      Fail(key, std::string("must be a non-negative integer, got ") + Describe(v));
    }
    return v.get<uint64_t>();
  }
  bool Bool(const std::string& key) const {
    const json& v = Get(key);
    if (!v.is_boolean()) Fail(key, std::string("must be a boolean, got ") + v.type_name());
    return v.get<bool>();
  }
  std::string Str(const std::string& key) const {
    const json& v = Get(key);
    if (!v.is_string()) Fail(key, std::string("must be a string, got ") + v.type_name());
    return v.get<std::string>();
  }
  const json& Array(const std::string& key) const {
    const json& v = Get(key);
    if (!v.is_array()) Fail(key, std::string("must be an array, got ") + v.type_name());
    return v;
  }
  const json& Object(const std::string& key) const {
    const json& v = Get(key);
    if (!v.is_object()) Fail(key, std::string("must be an object, got ") + v.type_name());
    return v;
  }

 private:
  static std::string Describe(const json& v) {
    if (v.is_number_integer()) return "negative integer " + v.dump();
    return v.type_name();
  }
  int CheckInt(const std::string& key, const json& v, int64_t lo, int64_t hi) const {
    if (!v.is_number_integer()) {
      Fail(key, std::string("must be an integer, got ") + v.type_name() +
                    (v.is_number_float() ? " " + v.dump() : ""));
    }
    const bool too_big = v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(hi);
    const int64_t x = too_big ? hi : v.get<int64_t>();
    if (too_big || x < lo || x > hi) {
      Fail(key, v.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return static_cast<int>(x);
  }

  const json& j_;
  std::string file_;
  std::string where_;
};

// a relative path inside the dataset folder: no absolute paths, no "..", no hidden names
bool SafeRelative(const std::string& p) {
  if (p.empty() || p[0] == '/') return false;
  for (const auto& part : fs::path(p)) {
    const std::string s = part.string();
    if (s == ".." || s == "." || (!s.empty() && s[0] == '.')) return false;
  }
  return true;
}

// checks the labels of one episode (shared by the manifest reader and the writer)
void CheckLabels(bool success, int length, std::optional<int> onset, FailureType type,
                 const std::function<void(const std::string&, const std::string&)>& fail) {
  if (onset) {
    if (success)
      fail("onset_step", "must be null on a success (got " + std::to_string(*onset) + ")");
    if (*onset < 0 || *onset >= length) {
      fail("onset_step", std::to_string(*onset) + " is outside [0, length) = [0, " +
                             std::to_string(length) + ")");
    }
  }
  if (success && type != FailureType::kNone) {
    fail("failure_type",
         std::string("must be 'none' on a success (got '") + FailureTypeName(type) + "')");
  }
}

Dataset ParseManifest(const json& j, const std::string& file) {
  Dataset ds;
  const Fields top(j, file, "",
                   {"schema_version", "suite", "policy", "embed_dim", "action_dim", "control_hz",
                    "tasks", "provenance", "episodes", "sample_stat_names", "cameras"});
  // the version first: a future schema may have other fields
  {
    const json& v = top.Get("schema_version");
    if (!v.is_number_integer()) {
      top.Fail("schema_version", std::string("must be an integer, got ") + v.type_name());
    }
    if (v != kSchemaVersion) {
      top.Fail("schema_version", "unknown schema version " + v.dump() + " (this build reads " +
                                     std::to_string(kSchemaVersion) + ")");
    }
  }
  DatasetInfo& info = ds.info;
  info.schema_version = kSchemaVersion;
  info.suite = top.Str("suite");
  if (info.suite.empty()) top.Fail("suite", "must not be empty");
  info.policy = top.Str("policy");
  if (info.policy.empty()) top.Fail("policy", "must not be empty");
  info.embed_dim = top.Int("embed_dim", 1);
  info.action_dim = top.Int("action_dim", 1);
  info.control_hz = top.Int("control_hz", 0);
  info.provenance = top.Object("provenance");
  if (top.Has("sample_stat_names")) {
    const json& names = top.Array("sample_stat_names");
    for (size_t i = 0; i < names.size(); ++i) {
      if (!names[i].is_string() || names[i].get<std::string>().empty())
        top.Fail("sample_stat_names", "[" + std::to_string(i) + "] must be a non-empty string");
      const std::string n = names[i].get<std::string>();
      if (std::find(info.sample_stat_names.begin(), info.sample_stat_names.end(), n) !=
          info.sample_stat_names.end())
        top.Fail("sample_stat_names", "duplicate name '" + n + "'");
      info.sample_stat_names.push_back(n);
    }
  }

  if (top.Has("cameras")) {
    const json& cams = top.Array("cameras");
    if (cams.empty()) top.Fail("cameras", "must not be empty when given");
    for (size_t i = 0; i < cams.size(); ++i) {
      if (!cams[i].is_string() || cams[i].get<std::string>().empty())
        top.Fail("cameras", "[" + std::to_string(i) + "] must be a non-empty string");
      const std::string n = cams[i].get<std::string>();
      if (std::find(info.cameras.begin(), info.cameras.end(), n) != info.cameras.end())
        top.Fail("cameras", "duplicate camera '" + n + "'");
      info.cameras.push_back(n);
    }
  }

  const json& tasks = top.Array("tasks");
  std::map<int, size_t> task_index;
  for (size_t i = 0; i < tasks.size(); ++i) {
    const Fields t(tasks[i], file, "tasks[" + std::to_string(i) + "]",
                   {"id", "name", "instruction"});
    TaskInfo task;
    task.id = t.Int("id", 0);
    task.name = t.Str("name");
    task.instruction = t.Str("instruction");
    if (!task_index.emplace(task.id, i).second) {
      t.Fail("id", "duplicate task id " + std::to_string(task.id));
    }
    info.tasks.push_back(std::move(task));
  }

  const json& eps = top.Array("episodes");
  std::map<int, size_t> seen_ids;
  std::map<std::string, size_t> seen_dirs;
  for (size_t i = 0; i < eps.size(); ++i) {
    const Fields e(eps[i], file, "episodes[" + std::to_string(i) + "]",
                   {"id", "task", "seed", "success", "length", "onset_step", "failure_type",
                    "video", "has_layers", "has_samples", "has_tokens", "has_sample_stats",
                    "has_images", "has_proprio", "instruction", "dir"});
    EpisodeMeta m;
    m.id = e.Int("id", 0);
    if (auto [it, fresh] = seen_ids.emplace(m.id, i); !fresh) {
      e.Fail("id", "duplicate episode id " + std::to_string(m.id) + " (also episodes[" +
                       std::to_string(it->second) + "])");
    }
    m.task = e.Int("task");
    if (!task_index.count(m.task)) {
      e.Fail("task", "task id " + std::to_string(m.task) + " is not in the task list");
    }
    m.seed = e.U64("seed");
    m.success = e.Bool("success");
    m.length = e.Int("length", 0);
    m.onset_step = e.OptInt("onset_step");
    {
      const std::string name = e.Str("failure_type");
      try {
        m.failure_type = ParseFailureType(name);
      } catch (const Error& err) {
        e.Fail("failure_type", err.what());
      }
    }
    CheckLabels(m.success, m.length, m.onset_step, m.failure_type,
                [&](const std::string& k, const std::string& w) { e.Fail(k, w); });
    m.video = e.Str("video");
    if (!m.video.empty() && !SafeRelative(m.video)) {
      e.Fail("video", "'" + m.video + "' must be a relative path inside the dataset folder");
    }
    m.has_layers = e.Bool("has_layers");
    m.has_samples = e.Bool("has_samples");
    m.has_tokens = e.Bool("has_tokens");
    m.has_sample_stats = e.Has("has_sample_stats") && e.Bool("has_sample_stats");
    if (m.has_sample_stats && info.sample_stat_names.empty())
      e.Fail("has_sample_stats", "is true but the dataset lists no sample_stat_names");
    m.has_images = e.Has("has_images") && e.Bool("has_images");
    if (m.has_images && info.cameras.empty())
      e.Fail("has_images", "is true but the dataset lists no cameras");
    m.has_proprio = e.Has("has_proprio") && e.Bool("has_proprio");
    if (e.Has("instruction")) m.instruction = e.Str("instruction");
    m.dir = e.Str("dir");
    if (!SafeRelative(m.dir)) {
      e.Fail("dir", "'" + m.dir + "' must be a relative path inside the dataset folder");
    }
    if (auto [it, fresh] = seen_dirs.emplace(m.dir, i); !fresh) {
      e.Fail("dir",
             "'" + m.dir + "' is also the folder of episodes[" + std::to_string(it->second) + "]");
    }
    ds.metas.push_back(std::move(m));
  }
  std::sort(ds.metas.begin(), ds.metas.end(),
            [](const EpisodeMeta& a, const EpisodeMeta& b) { return a.id < b.id; });
  return ds;
}

json ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(path + ": " + (fs::exists(path) ? "cannot open" : "missing file"));
  }
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::exception& e) {
    // a syntax error, or a number that overflows (out_of_range): both are the file's fault
    throw Error(path + ": JSON syntax error: " + e.what());
  }
}

json ManifestJson(const DatasetInfo& info, const std::vector<EpisodeMeta>& metas) {
  json j = InfoToJson(info);
  json eps = json::array();
  for (const auto& m : metas) eps.push_back(MetaToJson(m));
  j["episodes"] = std::move(eps);
  return j;
}

// --- arrays ---

bool AllFinite(const float* p, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) return false;
  }
  return true;
}

// the first non-finite value, described for an error message
std::string FirstNonFinite(const float* p, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) {
      return std::string(std::isnan(p[i]) ? "NaN" : "Inf") + " at flat index " + std::to_string(i);
    }
  }
  return "";
}

const char* DtypeName(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::kFloat32: return "float32 '<f4'";
    case NpyDtype::kInt32: return "int32 '<i4'";
    case NpyDtype::kUInt8: return "uint8 '|u1'";
  }
  return "?";
}

// reads one array of the episode folder and checks existence, dtype and rank
NpyArray ReadArray(const fs::path& folder, const std::string& name, NpyDtype dtype, size_t rank,
                   const std::string& why) {
  const std::string path = Join(folder, name + ".npy");
  if (!fs::exists(path)) throw Error(path + ": missing file (" + why + ")");
  NpyArray a = ReadNpy(path);
  if (a.dtype != dtype) {
    throw Error(path + ": dtype: expected " + DtypeName(dtype) + ", file has " +
                DtypeName(a.dtype));
  }
  if (a.shape.size() != rank) {
    throw Error(path + ": shape: expected rank " + std::to_string(rank) + ", file has shape " +
                ShapeStr(a.shape));
  }
  if (dtype == NpyDtype::kFloat32 && !AllFinite(a.f32.data(), a.f32.size())) {
    throw Error(path + ": values: " + FirstNonFinite(a.f32.data(), a.f32.size()) +
                " (arrays must be finite)");
  }
  return a;
}

// want[i] < 0 means "any size >= 1"
bool ShapeMatches(const std::vector<int64_t>& shape, const std::vector<int64_t>& want) {
  if (shape.size() != want.size()) return false;
  for (size_t i = 0; i < want.size(); ++i) {
    if (want[i] < 0 ? shape[i] < 1 : shape[i] != want[i]) return false;
  }
  return true;
}

void ExpectShape(const fs::path& folder, const std::string& name, const NpyArray& a,
                 const std::vector<int64_t>& want, const std::string& meaning) {
  if (!ShapeMatches(a.shape, want)) {
    std::string w = "[";
    for (size_t i = 0; i < want.size(); ++i) {
      w += (i ? ", " : "") + (want[i] < 0 ? std::string(">=1") : std::to_string(want[i]));
    }
    throw Error(Join(folder, name + ".npy") + ": shape: " + ShapeStr(a.shape) +
                " disagrees with the manifest, which implies " + w + "] (" + meaning + ")");
  }
}

MatrixF ToMatrix(NpyArray&& a) {
  MatrixF m(a.shape[0], a.shape[1]);
  if (m.size() > 0) std::memcpy(m.data(), a.f32.data(), a.f32.size() * sizeof(float));
  return m;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  int err = ok ? 0 : errno;
  const bool closed = std::fclose(f) == 0;
  if (!closed && ok) err = errno;
  if (!ok || !closed) throw Error(WriteFailure(path, text.size(), err));
}

void Rename(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw Error(to.string() + ": cannot rename " + from.string() + " into place: " + ec.message());
}

}  // namespace

std::string EpisodeDirName(int episode_id) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "ep_%06d", episode_id);
  return buf;
}

namespace {

// the fields an Episode and its EpisodeMeta share, copied either way
template <class From, class To>
void CopyLabels(const From& from, To& to) {
  to.id = from.id;
  to.task = from.task;
  to.seed = from.seed;
  to.success = from.success;
  to.length = from.length;
  to.onset_step = from.onset_step;
  to.failure_type = from.failure_type;
  to.video = from.video;
  to.instruction = from.instruction;
}

}  // namespace

EpisodeMeta MetaOf(const Episode& e) {
  EpisodeMeta m;
  CopyLabels(e, m);
  m.has_layers = e.layers.has_value();
  m.has_samples = e.samples.has_value();
  m.has_tokens = e.token_prob.has_value() && e.token_entropy.has_value();
  m.has_sample_stats = e.sample_stats.has_value();
  m.has_images = e.images.has_value();
  m.has_proprio = e.proprio.has_value();
  m.dir = EpisodeDirName(e.id);
  return m;
}

nlohmann::json InfoToJson(const DatasetInfo& info) {
  json tasks = json::array();
  for (const auto& t : info.tasks) {
    tasks.push_back({{"id", t.id}, {"name", t.name}, {"instruction", t.instruction}});
  }
  json j = {{"schema_version", info.schema_version},
          {"suite", info.suite},
          {"policy", info.policy},
          {"embed_dim", info.embed_dim},
          {"action_dim", info.action_dim},
          {"control_hz", info.control_hz},
          {"tasks", std::move(tasks)},
          {"provenance", info.provenance}};
  if (!info.sample_stat_names.empty()) j["sample_stat_names"] = info.sample_stat_names;
  if (!info.cameras.empty()) j["cameras"] = info.cameras;
  return j;
}

nlohmann::json MetaToJson(const EpisodeMeta& m) {
  json j = {{"id", m.id},
          {"task", m.task},
          {"seed", m.seed},  // uint64_t: stored as an unsigned JSON integer
          {"success", m.success},
          {"length", m.length},
          {"onset_step", m.onset_step ? json(*m.onset_step) : json(nullptr)},
          {"failure_type", FailureTypeName(m.failure_type)},
          {"video", m.video},
          {"has_layers", m.has_layers},
          {"has_samples", m.has_samples},
          {"has_tokens", m.has_tokens},
          {"dir", m.dir}};
  if (m.has_sample_stats) j["has_sample_stats"] = true;
  if (m.has_images) j["has_images"] = true;
  if (m.has_proprio) j["has_proprio"] = true;
  if (!m.instruction.empty()) j["instruction"] = m.instruction;
  return j;
}

void ValidateEpisode(const DatasetInfo& info, const Episode& e) {
  const std::string where = "episode " + std::to_string(e.id);
  auto fail = [&](const std::string& field, const std::string& what) {
    throw Error(where + ": " + field + ": " + what);
  };
  if (e.id < 0) fail("id", "must be >= 0");
  if (std::none_of(info.tasks.begin(), info.tasks.end(),
                   [&](const TaskInfo& t) { return t.id == e.task; })) {
    fail("task", "task id " + std::to_string(e.task) + " is not in the task list");
  }
  if (e.length < 0) fail("length", "must be >= 0");
  CheckLabels(e.success, e.length, e.onset_step, e.failure_type, fail);
  if (!e.video.empty() && !SafeRelative(e.video)) {
    fail("video", "'" + e.video + "' must be a relative path inside the dataset folder");
  }
  const int64_t T = e.length, d = info.embed_dim, A = info.action_dim;
  auto matrix = [&](const char* name, const MatrixF& m, int64_t rows, int64_t cols) {
    if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols) || m.cols() < 1) {
      fail(name, "shape [" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) +
                     "] but expected [" + std::to_string(rows) + ", " +
                     (cols >= 0 ? std::to_string(cols) : std::string(">=1")) + "]");
    }
    if (!AllFinite(m.data(), static_cast<size_t>(m.size()))) {
      fail(name, FirstNonFinite(m.data(), static_cast<size_t>(m.size())));
    }
  };
  matrix("embeddings", e.embeddings, T, d);
  matrix("actions", e.actions, T, A);
  auto tensor = [&](const char* name, const TensorF& t, const std::vector<int64_t>& want) {
    if (!ShapeMatches(t.shape, want))
      fail(name, "shape " + ShapeStr(t.shape) + " disagrees with the dataset's dims");
    if (static_cast<int64_t>(t.data.size()) != t.size()) {
      fail(name, "data has " + std::to_string(t.data.size()) + " values but shape " +
                     ShapeStr(t.shape) + " needs " + std::to_string(t.size()));
    }
    if (!AllFinite(t.data.data(), t.data.size())) {
      fail(name, FirstNonFinite(t.data.data(), t.data.size()));
    }
  };
  if (e.layers) tensor("layers", *e.layers, {T, -1, d});
  if (e.samples) {
    if (e.samples->shape.size() == 4 && e.samples->shape[0] == 0) {
      tensor("samples", *e.samples, {0, -1, -1, A});
    } else {
      tensor("samples", *e.samples, {-1, -1, -1, A});
    }
    if (static_cast<int64_t>(e.inference_steps.size()) != e.samples->shape[0]) {
      fail("inference_steps",
           "has " + std::to_string(e.inference_steps.size()) +
               " entries but samples has M = " + std::to_string(e.samples->shape[0]));
    }
    for (size_t i = 0; i < e.inference_steps.size(); ++i) {
      if (e.inference_steps[i] < 0 || e.inference_steps[i] >= T) {
        fail("inference_steps", "[" + std::to_string(i) +
                                    "] = " + std::to_string(e.inference_steps[i]) +
                                    " is outside [0, length)");
      }
    }
  } else if (!e.inference_steps.empty()) {
    fail("inference_steps", "given without samples");
  }
  if (e.token_prob.has_value() != e.token_entropy.has_value()) {
    fail(e.token_prob ? "token_entropy" : "token_prob",
         "token_prob and token_entropy come together");
  }
  if (e.token_prob) {
    matrix("token_prob", *e.token_prob, T, -1);
    matrix("token_entropy", *e.token_entropy, T, e.token_prob->cols());
  }
  if (e.sample_stats) {
    if (e.sample_stats->names != info.sample_stat_names) {
      fail("sample_stats", "column names differ from the dataset's sample_stat_names");
    }
    matrix("sample_stats", e.sample_stats->values, T, int64_t(info.sample_stat_names.size()));
  }
  if (e.proprio) matrix("proprio", *e.proprio, T, -1);
  if (e.images) {
    const ImagesU8& im = *e.images;
    if (info.cameras.empty()) fail("images", "given but the dataset lists no cameras");
    const int64_t V = static_cast<int64_t>(info.cameras.size());
    if (im.shape.size() != 5 || im.shape[0] != T || im.shape[1] != V || im.shape[2] < 1 ||
        im.shape[3] != im.shape[2] || im.shape[4] != 3) {
      fail("images", "shape " + ShapeStr(im.shape) + " but expected [T, V, H, W, 3] with T = " +
                         std::to_string(T) + ", V = " + std::to_string(V) +
                         " cameras and square H = W >= 1");
    }
    if (static_cast<int64_t>(im.data.size()) != im.size()) {
      fail("images", "data has " + std::to_string(im.data.size()) + " values but shape " +
                         ShapeStr(im.shape) + " needs " + std::to_string(im.size()));
    }
  }
}

// --- reading ---

Dataset OpenDataset(const std::string& dir) {
  const std::string path = Join(dir, kManifest);
  if (!fs::is_directory(dir)) throw Error(dir + ": dataset folder does not exist");
  Dataset ds = ParseManifest(ReadJsonFile(path), path);
  ds.dir = dir;
  for (const auto& m : ds.metas) {
    if (!fs::is_directory(fs::path(dir) / m.dir)) {
      throw Error(Join(dir, m.dir) + ": missing episode folder (field dir of episode " +
                  std::to_string(m.id) + " in " + path + ")");
    }
  }
  return ds;
}

Episode LoadEpisode(const Dataset& ds, const EpisodeMeta& meta) {
  const fs::path folder = fs::path(ds.dir) / meta.dir;
  const int64_t T = meta.length, d = ds.info.embed_dim, A = ds.info.action_dim;
  const std::string lenstr = "T = length " + std::to_string(T);
  Episode e;
  CopyLabels(meta, e);

  NpyArray emb = ReadArray(folder, "embeddings", NpyDtype::kFloat32, 2, "required");
  ExpectShape(folder, "embeddings", emb, {T, d}, lenstr + ", d = embed_dim " + std::to_string(d));
  e.embeddings = ToMatrix(std::move(emb));
  NpyArray act = ReadArray(folder, "actions", NpyDtype::kFloat32, 2, "required");
  ExpectShape(folder, "actions", act, {T, A}, lenstr + ", A = action_dim " + std::to_string(A));
  e.actions = ToMatrix(std::move(act));

  if (meta.has_layers) {
    NpyArray a = ReadArray(folder, "layers", NpyDtype::kFloat32, 3, "has_layers is true");
    ExpectShape(folder, "layers", a, {T, -1, d},
                lenstr + ", L >= 1, d = embed_dim " + std::to_string(d));
    e.layers = TensorF{std::move(a.shape), std::move(a.f32)};
  }
  if (meta.has_samples) {
    NpyArray s = ReadArray(folder, "samples", NpyDtype::kFloat32, 4, "has_samples is true");
    const int64_t M = s.shape[0];
    ExpectShape(folder, "samples", s, {M, -1, -1, A},
                "[M, N, H, A] with N, H >= 1 and A = action_dim " + std::to_string(A));
    NpyArray steps =
        ReadArray(folder, "inference_steps", NpyDtype::kInt32, 1, "has_samples is true");
    ExpectShape(folder, "inference_steps", steps, {M}, "M = samples.shape[0]");
    for (size_t i = 0; i < steps.i32.size(); ++i) {
      if (steps.i32[i] < 0 || steps.i32[i] >= T) {
        throw Error(Join(folder, "inference_steps.npy") + ": values: inference_steps[" +
                    std::to_string(i) + "] = " + std::to_string(steps.i32[i]) +
                    " is outside [0, T) = [0, " + std::to_string(T) + ")");
      }
    }
    e.samples = TensorF{std::move(s.shape), std::move(s.f32)};
    e.inference_steps = std::move(steps.i32);
  }
  if (meta.has_tokens) {
    NpyArray p = ReadArray(folder, "token_prob", NpyDtype::kFloat32, 2, "has_tokens is true");
    ExpectShape(folder, "token_prob", p, {T, -1}, lenstr + ", K >= 1");
    NpyArray h = ReadArray(folder, "token_entropy", NpyDtype::kFloat32, 2, "has_tokens is true");
    ExpectShape(folder, "token_entropy", h, {T, p.shape[1]}, lenstr + ", K = token_prob.shape[1]");
    e.token_prob = ToMatrix(std::move(p));
    e.token_entropy = ToMatrix(std::move(h));
  }
  if (meta.has_sample_stats) {
    const int64_t S = int64_t(ds.info.sample_stat_names.size());
    NpyArray a = ReadArray(folder, "sample_stats", NpyDtype::kFloat32, 2, "has_sample_stats is true");
    ExpectShape(folder, "sample_stats", a, {T, S},
                lenstr + ", S = " + std::to_string(S) + " sample_stat_names");
    e.sample_stats = Episode::SampleStats{ds.info.sample_stat_names, ToMatrix(std::move(a))};
  }
  if (meta.has_proprio) {
    NpyArray a = ReadArray(folder, "proprio", NpyDtype::kFloat32, 2, "has_proprio is true");
    ExpectShape(folder, "proprio", a, {T, -1}, lenstr + ", P >= 1");
    e.proprio = ToMatrix(std::move(a));
  }
  if (meta.has_images) {
    const int64_t V = static_cast<int64_t>(ds.info.cameras.size());
    NpyArray a = ReadArray(folder, "images", NpyDtype::kUInt8, 5, "has_images is true");
    const int64_t H = a.shape[2];
    ExpectShape(folder, "images", a, {T, V, H < 1 ? 1 : H, H < 1 ? 1 : H, 3},
                "[T, V, H, W, 3] with " + lenstr + ", V = " + std::to_string(V) +
                    " cameras, square H = W >= 1 and 3 channels");
    e.images = ImagesU8{std::move(a.shape), std::move(a.u8)};
  }
  return e;
}

std::vector<Episode> LoadAllEpisodes(const Dataset& ds) {
  std::vector<Episode> out;
  out.reserve(ds.metas.size());
  for (const auto& m : ds.metas) out.push_back(LoadEpisode(ds, m));
  return out;
}

// --- writing ---

DatasetWriter::DatasetWriter(const std::string& dir, const DatasetInfo& info)
    : dir_(dir), info_(info) {
  info_.schema_version = kSchemaVersion;
  const std::string manifest = Join(dir_, kManifest);
  // the writer's own info must pass the reader's checks
  ParseManifest(ManifestJson(info_, {}), "DatasetWriter(" + dir_ + ") info");

  // one writer per folder: a second one would delete the first one's temporary folders
  lock_fd_ = AcquireDirLock(dir_, "dataset folder");

  try {
    // resume: keep the complete episodes of an existing manifest
    if (fs::exists(manifest)) {
      const Dataset old = ParseManifest(ReadJsonFile(manifest), manifest);
      auto mismatch = [&](const char* field, const std::string& have, const std::string& want) {
        if (have != want) {
          throw Error(manifest + ": " + field + ": the existing dataset has " + have +
                      " but the writer was opened with " + want);
        }
      };
      mismatch("suite", "'" + old.info.suite + "'", "'" + info_.suite + "'");
      mismatch("policy", "'" + old.info.policy + "'", "'" + info_.policy + "'");
      mismatch("embed_dim", std::to_string(old.info.embed_dim), std::to_string(info_.embed_dim));
      mismatch("action_dim", std::to_string(old.info.action_dim), std::to_string(info_.action_dim));
      auto names = [](const std::vector<std::string>& v) {
        std::string out = "[";
        for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
        return out + "]";
      };
      mismatch("cameras", names(old.info.cameras), names(info_.cameras));
      for (const auto& m : old.metas) {
        if (!fs::is_directory(fs::path(dir_) / m.dir)) continue;  // removed by hand: recollect
        if (std::none_of(info_.tasks.begin(), info_.tasks.end(),
                         [&](const TaskInfo& t) { return t.id == m.task; })) {
          throw Error(manifest + ": task: episode " + std::to_string(m.id) + " has task " +
                      std::to_string(m.task) + ", which the writer's task list lacks");
        }
        metas_.push_back(m);
      }
    }

    // clean up after a killed run: temporary folders and episode folders never listed
    std::set<std::string> listed;
    for (const auto& m : metas_) listed.insert(m.dir);
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      const bool tmp = name.rfind(kTmpPrefix, 0) == 0 || name == std::string(kManifest) + ".tmp";
      const bool orphan =
          entry.is_directory() && name.size() == 9 && name.rfind("ep_", 0) == 0 &&
          std::all_of(name.begin() + 3, name.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
          !listed.count(name);
      if (tmp || orphan) fs::remove_all(entry.path());
    }
    std::lock_guard<std::mutex> lock(mu_);
    WriteManifestLocked();
  } catch (...) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw;
  }
}

DatasetWriter::~DatasetWriter() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // closing releases the flock
}

std::string DatasetWriter::VideoPath(int episode_id) {
  return "videos/" + EpisodeDirName(episode_id) + ".mp4";
}

bool DatasetWriter::Has(int episode_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  return std::any_of(metas_.begin(), metas_.end(),
                     [&](const EpisodeMeta& m) { return m.id == episode_id; });
}

void DatasetWriter::Write(const Episode& episode) {
  ValidateEpisode(info_, episode);
  const EpisodeMeta meta = MetaOf(episode);
  if (!meta.video.empty() && !fs::exists(fs::path(dir_) / meta.video)) {
    throw Error("episode " + std::to_string(episode.id) + ": video: " + Join(dir_, meta.video) +
                " does not exist (write it before Write())");
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    const bool listed = std::any_of(metas_.begin(), metas_.end(),
                                    [&](const EpisodeMeta& m) { return m.id == episode.id; });
    if (listed || pending_.count(episode.id)) {
      throw Error(dir_ + ": episode " + std::to_string(episode.id) + ": duplicate episode id");
    }
    pending_.insert(episode.id);
  }

  // arrays go into a temporary folder outside the lock, so threads write in parallel
  const fs::path tmp = fs::path(dir_) / (kTmpPrefix + meta.dir + "_" + TempSuffix());
  const fs::path final_dir = fs::path(dir_) / meta.dir;
  try {
    std::error_code ec;
    fs::create_directory(tmp, ec);
    if (ec) throw Error(tmp.string() + ": cannot create: " + ec.message());
    auto matrix = [&](const char* name, const MatrixF& m) {
      WriteNpyF32(Join(tmp, std::string(name) + ".npy"), {m.rows(), m.cols()}, m.data());
    };
    matrix("embeddings", episode.embeddings);
    matrix("actions", episode.actions);
    if (episode.layers) {
      WriteNpyF32(Join(tmp, "layers.npy"), episode.layers->shape, episode.layers->data.data());
    }
    if (episode.samples) {
      WriteNpyF32(Join(tmp, "samples.npy"), episode.samples->shape, episode.samples->data.data());
      WriteNpyI32(Join(tmp, "inference_steps.npy"),
                  {static_cast<int64_t>(episode.inference_steps.size())},
                  episode.inference_steps.data());
    }
    if (meta.has_tokens) {
      matrix("token_prob", *episode.token_prob);
      matrix("token_entropy", *episode.token_entropy);
    }
    if (meta.has_sample_stats) matrix("sample_stats", episode.sample_stats->values);
    if (meta.has_proprio) matrix("proprio", *episode.proprio);
    if (meta.has_images) {
      WriteNpyU8(Join(tmp, "images.npy"), episode.images->shape, episode.images->data.data());
    }

    std::lock_guard<std::mutex> lock(mu_);
    // a folder left by a run killed between its rename and its manifest write
    if (fs::exists(final_dir)) fs::remove_all(final_dir);
    Rename(tmp, final_dir);
    metas_.push_back(meta);
    std::sort(metas_.begin(), metas_.end(),
              [](const EpisodeMeta& a, const EpisodeMeta& b) { return a.id < b.id; });
    try {
      WriteManifestLocked();
    } catch (...) {
      // unlisted again; the folder is an orphan that the next writer removes
      metas_.erase(std::find_if(metas_.begin(), metas_.end(),
                                [&](const EpisodeMeta& m) { return m.id == episode.id; }));
      throw;
    }
    pending_.erase(episode.id);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    std::lock_guard<std::mutex> lock(mu_);
    pending_.erase(episode.id);
    throw;
  }
}

void DatasetWriter::WriteManifestLocked() {
  const std::string path = Join(dir_, kManifest);
  const std::string tmp = path + ".tmp";
  WriteTextFile(tmp, ManifestJson(info_, metas_).dump(2) + "\n");
  Rename(tmp, path);
}

}  // namespace fdb::core
