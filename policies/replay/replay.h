// The replay adapter (DESIGN.md, "policies"): a dataset in our schema that was made from real
// VLA rollouts (scripts/convert_safe.py, docs/real-data.md) feeds the same protocol, methods,
// tables and report as a simulated one. Loading streams each .npy straight into the episode's
// own storage (one read per array, no per-element parsing, no second copy), so a 4 GB dataset
// loads at disk speed in about its own size of memory; every array is validated on the way.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/episode.h"

namespace fdb::policies {

struct ReplayOptions {
  int threads = 0;    // episodes loaded in parallel; 0: core::HardwareThreads()
  bool quiet = true;  // progress bar off
};

// A dataset and all its episodes, in manifest order (sorted by id).
struct ReplayData {
  core::Dataset dataset;
  std::vector<core::Episode> episodes;

  // the view the protocol and FailureScorer::Fit take
  std::vector<const core::Episode*> Pointers() const;
  uint64_t ArrayBytes() const;  // bytes of all arrays held in memory
};

// Opens DIR (core::OpenDataset checks the manifest: schema, fields, labels, duplicate ids,
// folders) and loads every episode with LoadReplayEpisode, then checks what must agree between
// episodes (layer count, token count, sample shape). Throws fdb::Error naming the file and
// the field.
ReplayData LoadReplay(const std::string& dir, const ReplayOptions& options = {});

// Loads one episode like core::LoadEpisode (same checks, equal result) but reads each array
// directly into the Episode's matrices. Throws fdb::Error naming the file and the field.
core::Episode LoadReplayEpisode(const core::Dataset& ds, const core::EpisodeMeta& meta);

// The shape of one .npy file, read from its header alone. Throws fdb::Error on a malformed
// header, an unsupported dtype or a file size that disagrees with the shape.
struct NpyHeader {
  bool is_float32 = true;  // else int32
  std::vector<int64_t> shape;
  uint64_t data_offset = 0;  // bytes before the data
};
NpyHeader ReadNpyHeader(const std::string& path);

// A read-only memory map of one validated .npy file: the data stays in the page cache, so
// opening costs no copy and no fresh memory (the path for streaming consumers; the protocol
// takes core::Episode from LoadReplay).
class MappedArray {
 public:
  MappedArray() = default;
  ~MappedArray();
  MappedArray(MappedArray&& other) noexcept;
  MappedArray& operator=(MappedArray&& other) noexcept;
  MappedArray(const MappedArray&) = delete;
  MappedArray& operator=(const MappedArray&) = delete;

  const std::vector<int64_t>& shape() const { return shape_; }
  const float* f32() const { return static_cast<const float*>(data_); }
  const int32_t* i32() const { return static_cast<const int32_t*>(data_); }
  // a rank-2 float array as a row-major matrix view
  Eigen::Map<const core::MatrixF> Matrix() const;

 private:
  friend class MappedArrayAccess;
  void* base_ = nullptr;
  size_t length_ = 0;
  const void* data_ = nullptr;
  std::vector<int64_t> shape_;
};

// One episode's arrays, mapped and validated exactly as LoadReplayEpisode validates them.
struct MappedEpisode {
  core::EpisodeMeta meta;
  MappedArray embeddings, actions;  // [T, d], [T, A]
  std::optional<MappedArray> layers, samples, inference_steps, token_prob, token_entropy, sample_stats;
};

struct MappedReplay {
  core::Dataset dataset;
  std::vector<MappedEpisode> episodes;  // manifest order
};

// Opens DIR like LoadReplay but maps every array instead of reading it into new memory; the
// validation (shapes, finiteness, inference steps, agreement between episodes) is the same and
// touches every value once. Throws fdb::Error naming the file and the field.
MappedReplay MapReplay(const std::string& dir, const ReplayOptions& options = {});

// How the protocol splits the tasks: `seen` tasks provide train / calibration / eval-seen
// episodes, `unseen` tasks are held out. The paper's split is 7 + 3 of 10 tasks.
struct SplitSpec {
  int seen = 7;
  int unseen = 3;
};

// The tasks that have at least one episode, sorted by id.
std::vector<int> TasksWithEpisodes(const core::Dataset& ds);

// Checks that the protocol can run on `ds` and returns the split to use. Without `requested`
// the paper's 7 / 3 split is used, which needs exactly 10 tasks with episodes; any other task
// count must give the counts explicitly. Requires seen >= 1, unseen >= 1, seen + unseen <= the
// number of tasks with episodes, and both successes and failures among the episodes. Throws
// fdb::Error with a message that says what to pass instead.
SplitSpec ResolveSplit(const core::Dataset& ds, const std::optional<SplitSpec>& requested);

}  // namespace fdb::policies
