// Dataset on disk: a folder with dataset.json plus one folder of .npy arrays per episode
// (docs/rollout-format.md). Writers are crash-safe; readers validate every field.
#pragma once

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/episode.h"

namespace fdb::core {

inline constexpr int kSchemaVersion = 1;

struct TaskInfo {
  int id = 0;
  std::string name;
  std::string instruction;
};

// Everything in dataset.json except the per-episode entries.
struct DatasetInfo {
  int schema_version = kSchemaVersion;
  std::string suite;           // "libero10", "vlabench", or a user's name for imported data
  std::string policy;          // "scripted", "openvla", "pi0", "pi05", "replay", ...
  int embed_dim = 0;           // d
  int action_dim = 0;          // A
  int control_hz = 0;          // environment steps per second (0 when unknown)
  std::vector<TaskInfo> tasks;
  nlohmann::json provenance = nlohmann::json::object();  // version, seed, date, machine, ...
  // columns of the episodes' sample_stats.npy (optional key; empty = no episode has one)
  std::vector<std::string> sample_stat_names;
  // the cameras of the episodes' images.npy, in axis-1 order (optional key; empty = no images)
  std::vector<std::string> cameras;
};

// The manifest entry of one episode: what can be known without loading its arrays.
struct EpisodeMeta {
  int id = 0;
  int task = 0;
  uint64_t seed = 0;
  bool success = false;
  int length = 0;
  std::optional<int> onset_step;
  FailureType failure_type = FailureType::kNone;
  std::string video;
  bool has_layers = false, has_samples = false, has_tokens = false;
  bool has_sample_stats = false;  // optional key, written only when true
  bool has_images = false, has_proprio = false;  // optional keys, written only when true
  std::string instruction;  // optional key, written only when not empty
  std::string dir;  // episode folder relative to the dataset folder, e.g. "ep_000042"
};

EpisodeMeta MetaOf(const Episode& e);

// "ep_000042": the folder of episode `id` inside a dataset.
std::string EpisodeDirName(int episode_id);

// Checks an in-memory episode against the dataset's dims and task list (shapes, finiteness,
// onset, labels) before it is written. Throws fdb::Error naming the episode and the field.
void ValidateEpisode(const DatasetInfo& info, const Episode& e);

// Writes episodes into a dataset folder. Each episode goes to a temporary folder that is
// renamed into place, then the manifest is rewritten through a temporary file and rename,
// so a killed run never leaves a listed but partial episode. Opening an existing dataset
// resumes it (its complete episodes are kept; `info` must agree on suite, policy and dims).
// Write() is safe to call from several threads.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& dir, const DatasetInfo& info);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  void Write(const Episode& episode);     // throws fdb::Error on a duplicate id or bad shape
  bool Has(int episode_id) const;         // already complete on disk
  const std::vector<EpisodeMeta>& episodes() const { return metas_; }
  const std::string& dir() const { return dir_; }
  // video files are written by the caller into dir() / VideoPath(id) before Write()
  static std::string VideoPath(int episode_id);  // "videos/ep_000042.mp4"

 private:
  void WriteManifestLocked();
  std::string dir_;
  DatasetInfo info_;
  std::vector<EpisodeMeta> metas_;
  std::set<int> pending_;  // ids being written right now (outside the lock)
  int lock_fd_ = -1;       // flock on DIR/.lock: one writer per folder
  mutable std::mutex mu_;
};

struct Dataset {
  std::string dir;
  DatasetInfo info;
  std::vector<EpisodeMeta> metas;  // manifest order, sorted by id
};

// Reads and validates dataset.json (schema version, every field, duplicate ids, episode
// folders present). Throws fdb::Error naming the file and the field.
Dataset OpenDataset(const std::string& dir);
// Loads and validates one episode's arrays against its manifest entry and the dataset's dims
// (existence, dtype, shape, finiteness). Throws fdb::Error naming the file and the field.
Episode LoadEpisode(const Dataset& ds, const EpisodeMeta& meta);
std::vector<Episode> LoadAllEpisodes(const Dataset& ds);

nlohmann::json InfoToJson(const DatasetInfo& info);
nlohmann::json MetaToJson(const EpisodeMeta& meta);

}  // namespace fdb::core
