#include "policies/replay/replay.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <set>
#include <string_view>
#include <utility>

#include "core/error.h"
#include "core/npy.h"
#include "core/progress.h"
#include "core/thread_pool.h"

namespace fdb::policies {

static_assert(std::endian::native == std::endian::little,
              "the replay loader reads little-endian .npy data in place");

namespace fs = std::filesystem;
using core::Dataset;
using core::Episode;
using core::EpisodeMeta;
using core::MatrixF;
using core::TensorF;

namespace {

// bytes per read() call: large enough to run at disk speed, small enough that the finiteness
// check finds the chunk still in cache
constexpr size_t kChunk = size_t{256} << 10;

// asks for transparent huge pages on a fresh, untouched buffer: the first touch of a multi-
// megabyte matrix then takes a few page faults instead of one per 4 KiB page
void AdviseHugePages(void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

std::string ShapeStr(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

void PreadAll(int fd, uint64_t offset, char* dst, size_t bytes, const std::string& path,
              const char* where) {
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, dst, bytes, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw Error(path + ": read failed in the " + where + ": " + std::strerror(errno));
    if (got == 0) throw Error(path + ": truncated: file ends inside the " + where);
    dst += got;
    offset += static_cast<uint64_t>(got);
    bytes -= static_cast<size_t>(got);
  }
}

uint64_t ElementCount(const std::vector<int64_t>& shape, const std::string& path) {
  uint64_t n = 1;
  for (int64_t s : shape) {
    if (s != 0 && n > std::numeric_limits<uint64_t>::max() / 8 / static_cast<uint64_t>(s)) {
      throw Error(path + ": shape: " + ShapeStr(shape) + " is too large");
    }
    n *= static_cast<uint64_t>(s);
  }
  return n;
}

// the header parser is core's (core/npy.h), shared with core::ReadNpy
NpyHeader ParseHeader(int fd, uint64_t file_size, const std::string& path) {
  const core::NpyHeader h = core::ReadNpyHeader(fd, file_size, path);
  return {h.dtype == core::NpyDtype::kFloat32, h.shape, h.data_offset};
}

// true when every float of p[0, n) is finite; branch-free so that it vectorises
bool ChunkFinite(const float* p, size_t n) {
  uint32_t bad = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t u = std::bit_cast<uint32_t>(p[i]);
    bad |= static_cast<uint32_t>((u & 0x7f800000u) == 0x7f800000u);
  }
  return bad == 0;
}

// "[3, 5]" for a flat index into an array of `shape`
std::string IndexStr(uint64_t flat, const std::vector<int64_t>& shape) {
  std::vector<int64_t> idx(shape.size());
  for (size_t k = shape.size(); k-- > 0;) {
    const auto s = static_cast<uint64_t>(std::max<int64_t>(shape[k], 1));
    idx[k] = static_cast<int64_t>(flat % s);
    flat /= s;
  }
  return ShapeStr(idx);
}

// one array file of an episode folder: opened, header parsed, dtype and rank checked
class ArrayFile {
 public:
  ArrayFile(const fs::path& folder, const std::string& name, bool want_float, size_t rank,
            const std::string& why)
      : path_((folder / (name + ".npy")).string()),
        fd_(::open(path_.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_.get() < 0) {
      if (errno == ENOENT) throw Error(path_ + ": missing file (" + why + ")");
      throw Error(path_ + ": cannot open: " + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd_.get(), &st) != 0) throw Error(path_ + ": cannot stat: " + std::strerror(errno));
    header_ = ParseHeader(fd_.get(), static_cast<uint64_t>(st.st_size), path_);
    if (header_.is_float32 != want_float) {
      throw Error(path_ + ": dtype: expected " +
                  std::string(want_float ? "float32 '<f4'" : "int32 '<i4'") + ", file has " +
                  (header_.is_float32 ? "float32" : "int32"));
    }
    if (header_.shape.size() != rank) {
      throw Error(path_ + ": shape: expected rank " + std::to_string(rank) + ", file has shape " +
                  ShapeStr(header_.shape));
    }
    ::posix_fadvise(fd_.get(), 0, 0, POSIX_FADV_SEQUENTIAL);
  }

  const std::vector<int64_t>& shape() const { return header_.shape; }
  const std::string& path() const { return path_; }

  // the float data in base[done, done + n) is finite, else an error naming the first bad index
  void CheckFinite(const char* base, uint64_t done, size_t n) const {
    const float* f = reinterpret_cast<const float*>(base + done);
    if (ChunkFinite(f, n / 4)) return;
    for (size_t i = 0; i < n / 4; ++i) {
      if (!std::isfinite(f[i])) {
        const uint64_t flat = done / 4 + i;
        throw Error(path_ + ": values: " + (std::isnan(f[i]) ? "NaN" : "Inf") + " at " +
                    IndexStr(flat, shape()) + " (flat index " + std::to_string(flat) +
                    "; arrays must be finite)");
      }
    }
  }

  // want[i] < 0 means "any size >= 1"; the message says what the manifest implies and why
  void ExpectShape(const std::vector<int64_t>& want, const std::string& meaning,
                   const std::string& hint = "") const {
    bool ok = shape().size() == want.size();
    for (size_t i = 0; ok && i < want.size(); ++i) {
      ok = want[i] < 0 ? shape()[i] >= 1 : shape()[i] == want[i];
    }
    if (ok) return;
    std::string w = "[";
    for (size_t i = 0; i < want.size(); ++i) {
      w += (i ? ", " : "") + (want[i] < 0 ? std::string(">=1") : std::to_string(want[i]));
    }
    throw Error(path_ + ": shape: " + ShapeStr(shape()) +
                " disagrees with the manifest, which implies " + w + "] (" + meaning + ")" +
                (hint.empty() ? "" : ": " + hint));
  }

  // reads the whole data block into dst (as many bytes as the shape holds); float data is
  // checked for finiteness chunk by chunk while it is still in cache
  void ReadInto(void* dst) const {
    const uint64_t count = ElementCount(shape(), path_);
    const uint64_t bytes = count * 4;
    char* out = static_cast<char*>(dst);
    AdviseHugePages(dst, static_cast<size_t>(bytes));
    for (uint64_t done = 0; done < bytes;) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(kChunk, bytes - done));
      PreadAll(fd_.get(), header_.data_offset + done, out + done, n, path_, "data");
      if (header_.is_float32) CheckFinite(out, done, n);
      done += n;
    }
  }

  // maps the file read-only (MAP_POPULATE: one call instead of a fault per page) and checks
  // the data's finiteness through the map
  MappedArray Map() const;

  MatrixF Matrix() const {
    MatrixF m(shape()[0], shape()[1]);  // uninitialised: filled by the read
    ReadInto(m.data());
    return m;
  }
  TensorF Tensor() const {
    TensorF t;
    t.shape = shape();
    t.data.resize(static_cast<size_t>(ElementCount(shape(), path_)));
    ReadInto(t.data.data());
    return t;
  }

 private:
  std::string path_;
  Fd fd_;
  NpyHeader header_;
};

}  // namespace

// the friend that fills a MappedArray
class MappedArrayAccess {
 public:
  static MappedArray Make(void* base, size_t length, const void* data, std::vector<int64_t> shape) {
    MappedArray m;
    m.base_ = base;
    m.length_ = length;
    m.data_ = data;
    m.shape_ = std::move(shape);
    return m;
  }
};

namespace {

MappedArray ArrayFile::Map() const {
  const uint64_t bytes = ElementCount(shape(), path_) * 4;
  const size_t length = static_cast<size_t>(header_.data_offset + bytes);
  void* base = ::mmap(nullptr, length, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd_.get(), 0);
  if (base == MAP_FAILED) throw Error(path_ + ": cannot map: " + std::strerror(errno));
  MappedArray m = MappedArrayAccess::Make(
      base, length, static_cast<const char*>(base) + header_.data_offset, shape());
  if (header_.is_float32) {
    const char* data = static_cast<const char*>(base) + header_.data_offset;
    for (uint64_t done = 0; done < bytes; done += kChunk) {
      CheckFinite(data, done, static_cast<size_t>(std::min<uint64_t>(kChunk, bytes - done)));
    }
  }
  return m;
}

// the fields an Episode takes from its manifest entry
void CopyLabels(const EpisodeMeta& m, Episode& e) {
  e.id = m.id;
  e.task = m.task;
  e.seed = m.seed;
  e.success = m.success;
  e.length = m.length;
  e.onset_step = m.onset_step;
  e.failure_type = m.failure_type;
  e.video = m.video;
}

// an error for something that must agree between all episodes of a dataset
void CheckAgrees(const std::string& what, int64_t value, int64_t first, const std::string& path,
                 const std::string& first_path) {
  if (value == first) return;
  throw Error(path + ": shape: " + what + " = " + std::to_string(value) + " but " + first_path +
              " has " + what + " = " + std::to_string(first) +
              " (every episode of a dataset must agree)");
}

std::string ArrayPath(const Dataset& ds, const EpisodeMeta& m, const char* name) {
  return (fs::path(ds.dir) / m.dir / (std::string(name) + ".npy")).string();
}

}  // namespace

NpyHeader ReadNpyHeader(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw Error(path + ": cannot stat: " + std::strerror(errno));
  return ParseHeader(fd.get(), static_cast<uint64_t>(st.st_size), path);
}

namespace {

// Opens and checks every array of one episode against its manifest entry, then hands each
// checked ArrayFile to `take(name, file)`; LoadReplayEpisode reads them, MapReplay maps them.
template <class Take>
void VisitEpisodeArrays(const Dataset& ds, const EpisodeMeta& meta, Take&& take) {
  const fs::path folder = fs::path(ds.dir) / meta.dir;
  const int64_t T = meta.length, d = ds.info.embed_dim, A = ds.info.action_dim;
  const std::string lenstr = "T = length " + std::to_string(T);
  {
    const ArrayFile f(folder, "embeddings", true, 2, "required");
    std::string hint;
    if (f.shape()[1] != d) {
      hint = "embedding dimensions differ between episodes: this one has d = " +
             std::to_string(f.shape()[1]) + ", the dataset's embed_dim is " + std::to_string(d);
    } else if (f.shape()[0] != T) {
      hint = "array lengths disagree: " + std::to_string(f.shape()[0]) +
             " embedding rows for an episode of length " + std::to_string(T);
    }
    f.ExpectShape({T, d}, lenstr + ", d = embed_dim " + std::to_string(d), hint);
    take("embeddings", f);
  }
  {
    const ArrayFile f(folder, "actions", true, 2, "required");
    std::string hint;
    if (f.shape()[0] != T) {
      hint = "array lengths disagree: " + std::to_string(f.shape()[0]) +
             " action rows for an episode of length " + std::to_string(T);
    }
    f.ExpectShape({T, A}, lenstr + ", A = action_dim " + std::to_string(A), hint);
    take("actions", f);
  }
  if (meta.has_layers) {
    const ArrayFile f(folder, "layers", true, 3, "has_layers is true");
    f.ExpectShape({T, -1, d}, lenstr + ", L >= 1, d = embed_dim " + std::to_string(d));
    take("layers", f);
  }
  if (meta.has_samples) {
    const ArrayFile s(folder, "samples", true, 4, "has_samples is true");
    const int64_t M = s.shape()[0];
    s.ExpectShape({M, -1, -1, A},
                  "[M, N, H, A] with N, H >= 1 and A = action_dim " + std::to_string(A));
    const ArrayFile steps(folder, "inference_steps", false, 1, "has_samples is true");
    steps.ExpectShape({M}, "M = samples.shape[0]",
                      steps.shape()[0] != M ? "array lengths disagree" : "");
    take("samples", s);
    take("inference_steps", steps);
  }
  if (meta.has_tokens) {
    const ArrayFile p(folder, "token_prob", true, 2, "has_tokens is true");
    p.ExpectShape({T, -1}, lenstr + ", K >= 1", p.shape()[0] != T ? "array lengths disagree" : "");
    const ArrayFile h(folder, "token_entropy", true, 2, "has_tokens is true");
    h.ExpectShape({T, p.shape()[1]}, lenstr + ", K = token_prob.shape[1]",
                  h.shape()[0] != T ? "array lengths disagree" : "");
    take("token_prob", p);
    take("token_entropy", h);
  }
  if (meta.has_sample_stats) {
    const int64_t S = static_cast<int64_t>(ds.info.sample_stat_names.size());
    const ArrayFile f(folder, "sample_stats", true, 2, "has_sample_stats is true");
    f.ExpectShape({T, S}, lenstr + ", S = " + std::to_string(S) + " sample_stat_names",
                  f.shape()[0] != T ? "array lengths disagree" : "");
    take("sample_stats", f);
  }
}

void CheckInferenceSteps(const int32_t* steps, size_t m, int64_t T, const std::string& path) {
  for (size_t i = 0; i < m; ++i) {
    if (steps[i] < 0 || steps[i] >= T) {
      throw Error(path + ": values: inference_steps[" + std::to_string(i) + "] = " +
                  std::to_string(steps[i]) + " is outside [0, T) = [0, " + std::to_string(T) + ")");
    }
  }
}

// loads or maps every episode in parallel; the error of the lowest failing episode wins, so
// the message does not depend on scheduling
template <class Fn>
void ForEachEpisode(const Dataset& ds, const ReplayOptions& options, Fn&& fn) {
  const size_t n = ds.metas.size();
  std::vector<std::string> errors(n);
  {
    core::ThreadPool pool(options.threads > 0 ? options.threads : core::HardwareThreads());
    core::ProgressBar bar("load " + ds.dir, n, options.quiet);
    pool.ParallelFor(n, [&](size_t i, int) {
      try {
        fn(i);
      } catch (const Error& e) {
        errors[i] = e.what();
      }
      bar.Tick();
    });
  }
  for (const auto& e : errors) {
    if (!e.empty()) throw Error(e);
  }
}

// what the methods need to agree between episodes: layer count, token count, sample shape;
// shape_of(i, name) is the shape of episode i's array, or nullptr when it has none
template <class ShapeOf>
void CheckEpisodesAgree(const Dataset& ds, ShapeOf&& shape_of) {
  struct First {
    const std::vector<int64_t>* shape = nullptr;
    size_t episode = 0;
  };
  First layers, tokens, samples;
  auto check = [&](First& first, size_t i, const char* name, size_t axis, const std::string& what) {
    const std::vector<int64_t>* s = shape_of(i, name);
    if (!s) return;
    if (!first.shape) first = {s, i};
    CheckAgrees(what, (*s)[axis], (*first.shape)[axis], ArrayPath(ds, ds.metas[i], name),
                ArrayPath(ds, ds.metas[first.episode], name));
  };
  for (size_t i = 0; i < ds.metas.size(); ++i) {
    check(layers, i, "layers", 1, "L (layers)");
    check(tokens, i, "token_prob", 1, "K (action tokens)");
    const std::vector<int64_t>* s = shape_of(i, "samples");
    if (s && (*s)[0] > 0) {
      check(samples, i, "samples", 1, "N (samples per inference)");
      check(samples, i, "samples", 2, "H (chunk length)");
    }
  }
}

}  // namespace

Episode LoadReplayEpisode(const Dataset& ds, const EpisodeMeta& meta) {
  Episode e;
  CopyLabels(meta, e);
  VisitEpisodeArrays(ds, meta, [&](const std::string& name, const ArrayFile& f) {
    if (name == "embeddings") {
      e.embeddings = f.Matrix();
    } else if (name == "actions") {
      e.actions = f.Matrix();
    } else if (name == "layers") {
      e.layers = f.Tensor();
    } else if (name == "samples") {
      e.samples = f.Tensor();
    } else if (name == "inference_steps") {
      e.inference_steps.resize(static_cast<size_t>(f.shape()[0]));
      f.ReadInto(e.inference_steps.data());
      CheckInferenceSteps(e.inference_steps.data(), e.inference_steps.size(), meta.length,
                          f.path());
    } else if (name == "token_prob") {
      e.token_prob = f.Matrix();
    } else if (name == "token_entropy") {
      e.token_entropy = f.Matrix();
    } else {
      e.sample_stats = Episode::SampleStats{ds.info.sample_stat_names, f.Matrix()};
    }
  });
  return e;
}

MappedReplay MapReplay(const std::string& dir, const ReplayOptions& options) {
  MappedReplay out;
  out.dataset = core::OpenDataset(dir);
  const Dataset& ds = out.dataset;
  out.episodes.resize(ds.metas.size());
  ForEachEpisode(ds, options, [&](size_t i) {
    MappedEpisode& e = out.episodes[i];
    e.meta = ds.metas[i];
    VisitEpisodeArrays(ds, e.meta, [&](const std::string& name, const ArrayFile& f) {
      MappedArray m = f.Map();
      if (name == "embeddings") {
        e.embeddings = std::move(m);
      } else if (name == "actions") {
        e.actions = std::move(m);
      } else if (name == "layers") {
        e.layers = std::move(m);
      } else if (name == "samples") {
        e.samples = std::move(m);
      } else if (name == "inference_steps") {
        CheckInferenceSteps(m.i32(), static_cast<size_t>(m.shape()[0]), e.meta.length, f.path());
        e.inference_steps = std::move(m);
      } else if (name == "token_prob") {
        e.token_prob = std::move(m);
      } else if (name == "token_entropy") {
        e.token_entropy = std::move(m);
      } else {
        e.sample_stats = std::move(m);
      }
    });
  });
  CheckEpisodesAgree(ds, [&](size_t i, const std::string& name) -> const std::vector<int64_t>* {
    const MappedEpisode& e = out.episodes[i];
    const std::optional<MappedArray>* a = name == "layers"    ? &e.layers
                                          : name == "samples" ? &e.samples
                                                              : &e.token_prob;
    return a->has_value() ? &(*a)->shape() : nullptr;
  });
  return out;
}

MappedArray::~MappedArray() {
  if (base_) ::munmap(base_, length_);
}

MappedArray::MappedArray(MappedArray&& o) noexcept
    : base_(o.base_), length_(o.length_), data_(o.data_), shape_(std::move(o.shape_)) {
  o.base_ = nullptr;
  o.data_ = nullptr;
  o.length_ = 0;
}

MappedArray& MappedArray::operator=(MappedArray&& o) noexcept {
  if (this != &o) {
    if (base_) ::munmap(base_, length_);
    base_ = std::exchange(o.base_, nullptr);
    length_ = std::exchange(o.length_, 0);
    data_ = std::exchange(o.data_, nullptr);
    shape_ = std::move(o.shape_);
  }
  return *this;
}

Eigen::Map<const MatrixF> MappedArray::Matrix() const {
  FDB_CHECK_MSG(shape_.size() == 2, "MappedArray::Matrix needs a rank-2 array");
  return {f32(), shape_[0], shape_[1]};
}

ReplayData LoadReplay(const std::string& dir, const ReplayOptions& options) {
  ReplayData out;
  out.dataset = core::OpenDataset(dir);
  const Dataset& ds = out.dataset;
  out.episodes.resize(ds.metas.size());
  ForEachEpisode(ds, options,
                 [&](size_t i) { out.episodes[i] = LoadReplayEpisode(ds, ds.metas[i]); });
  CheckEpisodesAgree(ds, [&](size_t i, const std::string& name) -> const std::vector<int64_t>* {
    const Episode& e = out.episodes[i];
    if (name == "layers") return e.layers ? &e.layers->shape : nullptr;
    if (name == "samples") return e.samples ? &e.samples->shape : nullptr;
    return nullptr;  // tokens: below
  });
  // token counts: matrices carry no shape vector
  const Episode* first = nullptr;
  for (size_t i = 0; i < out.episodes.size(); ++i) {
    const Episode& e = out.episodes[i];
    if (!e.token_prob) continue;
    if (!first) first = &e;
    CheckAgrees(
        "K (action tokens)", e.token_prob->cols(), first->token_prob->cols(),
        ArrayPath(ds, ds.metas[i], "token_prob"),
        ArrayPath(ds, ds.metas[static_cast<size_t>(first - out.episodes.data())], "token_prob"));
  }
  return out;
}

std::vector<const Episode*> ReplayData::Pointers() const {
  std::vector<const Episode*> out;
  out.reserve(episodes.size());
  for (const auto& e : episodes) out.push_back(&e);
  return out;
}

uint64_t ReplayData::ArrayBytes() const {
  uint64_t floats = 0;
  for (const auto& e : episodes) {
    floats += static_cast<uint64_t>(e.embeddings.size() + e.actions.size());
    if (e.layers) floats += e.layers->data.size();
    if (e.samples) floats += e.samples->data.size();
    floats += e.inference_steps.size();
    if (e.token_prob) floats += static_cast<uint64_t>(e.token_prob->size());
    if (e.token_entropy) floats += static_cast<uint64_t>(e.token_entropy->size());
  }
  return floats * 4;
}

std::vector<int> TasksWithEpisodes(const Dataset& ds) {
  std::set<int> ids;
  for (const auto& m : ds.metas) ids.insert(m.task);
  return {ids.begin(), ids.end()};
}

SplitSpec ResolveSplit(const Dataset& ds, const std::optional<SplitSpec>& requested) {
  const std::string where = (fs::path(ds.dir) / "dataset.json").string();
  const std::vector<int> tasks = TasksWithEpisodes(ds);
  const int n = static_cast<int>(tasks.size());
  std::string ids;
  for (size_t i = 0; i < tasks.size(); ++i) ids += (i ? ", " : "") + std::to_string(tasks[i]);
  const std::string have = std::to_string(n) + " task" + (n == 1 ? "" : "s") +
                           " with episodes (ids " + (ids.empty() ? "none" : ids) + ")";
  if (n < 2) {
    throw Error(where +
                ": tasks: the protocol needs at least 2 tasks with episodes (one seen, "
                "one unseen), this dataset has " +
                have);
  }
  const SplitSpec paper;
  if (!requested && n != paper.seen + paper.unseen) {
    throw Error(where +
                ": tasks: the protocol's default split is 7 seen + 3 unseen of 10 "
                "tasks, but this dataset has " +
                have +
                "; give the split explicitly (seen >= 1, "
                "unseen >= 1, seen + unseen <= " +
                std::to_string(n) + ", e.g. seen " + std::to_string(n - std::max(1, n * 3 / 10)) +
                ", unseen " + std::to_string(std::max(1, n * 3 / 10)) + ")");
  }
  const SplitSpec s = requested.value_or(paper);
  if (s.seen < 1 || s.unseen < 1 || s.seen + s.unseen > n) {
    throw Error(where + ": tasks: cannot split " + have + " into " + std::to_string(s.seen) +
                " seen + " + std::to_string(s.unseen) +
                " unseen: need seen >= 1, unseen >= 1 "
                "and seen + unseen <= " +
                std::to_string(n));
  }
  const auto successes = std::count_if(ds.metas.begin(), ds.metas.end(),
                                       [](const EpisodeMeta& m) { return m.success; });
  const auto failures = static_cast<int64_t>(ds.metas.size()) - successes;
  if (successes == 0 || failures == 0) {
    throw Error(where + ": episodes: " + std::to_string(successes) + " successes and " +
                std::to_string(failures) +
                " failures; the protocol trains and calibrates on "
                "both labels, so it needs at least one of each");
  }
  return s;
}

}  // namespace fdb::policies
