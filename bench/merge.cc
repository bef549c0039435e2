#include "bench/merge.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"

namespace fdb::bench {

namespace fs = std::filesystem;

namespace {

const nlohmann::json* Field(const core::Dataset& ds, const char* key) {
  const auto it = ds.info.provenance.find(key);
  return it == ds.info.provenance.end() ? nullptr : &*it;
}

// the shard count a dataset was collected with or merged from (1: unsharded)
int ShardCount(const core::Dataset& ds) {
  if (const nlohmann::json* s = Field(ds, "shard"); s && s->is_object())
    return s->value("count", 1);
  if (const nlohmann::json* m = Field(ds, "merged"); m && m->is_object())
    return m->value("shard_count", 1);
  return 1;
}

// everything that must agree between the datasets of one collection, as text for the errors
std::vector<std::pair<std::string, std::string>> Identity(const core::Dataset& ds) {
  const core::DatasetInfo& i = ds.info;
  std::string tasks, cameras, stats;
  for (const core::TaskInfo& t : i.tasks) tasks += std::to_string(t.id) + ":" + t.name + ";";
  for (const std::string& c : i.cameras) cameras += c + ",";
  for (const std::string& s : i.sample_stat_names) stats += s + ",";
  auto prov = [&](const char* key) {
    const nlohmann::json* f = Field(ds, key);
    return f ? f->dump() : std::string("(none)");
  };
  return {{"suite", i.suite},
          {"policy", i.policy},
          {"embed_dim", std::to_string(i.embed_dim)},
          {"action_dim", std::to_string(i.action_dim)},
          {"control_hz", std::to_string(i.control_hz)},
          {"tasks", tasks},
          {"cameras", cameras},
          {"sample_stat_names", stats},
          {"provenance.seed", prov("seed")},
          {"provenance.episodes_per_task", prov("episodes_per_task")},
          {"provenance.task_ids", prov("task_ids")},
          {"provenance.fdbench_version", prov("fdbench_version")},
          {"provenance.policy_weights_hash", prov("policy_weights_hash")},
          {"shard count", std::to_string(ShardCount(ds))}};
}

// the regular files of an episode folder, by name
std::map<std::string, fs::path> EpisodeFiles(const core::Dataset& ds, const core::EpisodeMeta& m) {
  std::map<std::string, fs::path> files;
  for (const auto& entry : fs::directory_iterator(fs::path(ds.dir) / m.dir))
    if (entry.is_regular_file()) files[entry.path().filename().string()] = entry.path();
  return files;
}

// "" when the two copies of an episode are the same bytes, else what differs
std::string Difference(const core::Dataset& a, const core::EpisodeMeta& ma, const core::Dataset& b,
                       const core::EpisodeMeta& mb) {
  if (core::MetaToJson(ma) != core::MetaToJson(mb)) return "their manifest entries differ";
  const auto fa = EpisodeFiles(a, ma), fb = EpisodeFiles(b, mb);
  for (const auto& [name, path] : fa) {
    const auto it = fb.find(name);
    if (it == fb.end()) return name + " is only in " + a.dir;
    if (core::ReadFile(path.string()) != core::ReadFile(it->second.string())) return name + " differs";
  }
  for (const auto& [name, path] : fb)
    if (!fa.count(name)) return name + " is only in " + b.dir;
  if (!ma.video.empty() && core::ReadFile((fs::path(a.dir) / ma.video).string()) !=
                               core::ReadFile((fs::path(b.dir) / mb.video).string()))
    return ma.video + " differs";
  return "";
}

std::string Now() {
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return date;
}

}  // namespace

Completeness CheckCompleteness(const core::Dataset& ds) {
  Completeness c;
  const nlohmann::json* per_task = Field(ds, "episodes_per_task");
  const nlohmann::json* task_ids = Field(ds, "task_ids");
  if (!per_task || !per_task->is_number_integer() || !task_ids || !task_ids->is_array()) return c;
  c.known = true;
  c.shard_count = ShardCount(ds);
  Shard only{0, 1};
  if (const nlohmann::json* s = Field(ds, "shard"); s && s->is_object())
    only = Shard{s->value("index", 0), std::max(1, s->value("count", 1))};
  const int e = per_task->get<int>();
  std::set<int> present;
  for (const core::EpisodeMeta& m : ds.metas) present.insert(m.id);
  for (const nlohmann::json& t : *task_ids) {
    if (!t.is_number_integer()) continue;
    for (int k = 0; k < e; ++k) {
      const int id = t.get<int>() * e + k;
      if (!only.Holds(id)) continue;
      c.expected.push_back(id);
      if (!present.count(id)) c.missing.push_back(id);
    }
  }
  std::sort(c.expected.begin(), c.expected.end());
  std::sort(c.missing.begin(), c.missing.end());
  return c;
}

MergeSummary Merge(const MergeConfig& config) {
  if (config.inputs.empty()) throw Error("merge: no input dataset folders");
  if (config.out.empty()) throw Error("merge: --out is required");
  std::vector<core::Dataset> inputs;
  for (const std::string& dir : config.inputs) {
    if (fs::weakly_canonical(dir) == fs::weakly_canonical(config.out))
      throw Error("merge: input " + dir + " is the output folder");
    inputs.push_back(core::OpenDataset(dir));
    if (!Field(inputs.back(), "episodes_per_task"))
      throw Error("merge: " + dir + "/dataset.json: provenance.episodes_per_task: missing; merge takes "
                  "datasets written by fdbench collect (with or without --shard)");
  }
  // an earlier merge in out takes part in every check
  const bool out_exists = fs::exists(fs::path(config.out) / "dataset.json");
  if (!out_exists && fs::exists(config.out) &&
      !(fs::is_directory(config.out) && fs::is_empty(config.out)))
    throw Error("merge: --out " + config.out + " exists and is not a dataset folder");
  std::vector<core::Dataset> all = inputs;
  if (out_exists) all.push_back(core::OpenDataset(config.out));

  // 1. one collection: every identity field as the first input's
  const auto want = Identity(all.front());
  for (size_t i = 1; i < all.size(); ++i) {
    const auto have = Identity(all[i]);
    for (size_t f = 0; f < want.size(); ++f) {
      if (have[f].second != want[f].second)
        throw Error("merge: " + all[i].dir + ": " + want[f].first + " is " + have[f].second + " but " +
                    all.front().dir + " has " + want[f].first + " " + want[f].second);
    }
  }
  // 2. each id once, or the same bytes wherever it appears
  MergeSummary summary;
  std::map<int, std::pair<size_t, size_t>> source;  // id -> (dataset, meta index)
  for (size_t i = all.size(); i-- > 0;) {           // out first: what it has stays
    for (size_t k = 0; k < all[i].metas.size(); ++k) {
      const core::EpisodeMeta& m = all[i].metas[k];
      const auto [it, fresh] = source.emplace(m.id, std::make_pair(i, k));
      if (fresh) continue;
      const core::Dataset& other = all[it->second.first];
      const std::string diff = Difference(other, other.metas[it->second.second], all[i], m);
      if (!diff.empty())
        throw Error("merge: episode " + std::to_string(m.id) + " is in " + other.dir + " and in " +
                    all[i].dir + ", and " + diff);
      ++summary.duplicates;
    }
  }

  // 3. the merged manifest: the first input's, its provenance saying which shards it holds
  core::DatasetInfo info = all.front().info;
  const int shard_count = ShardCount(all.front());
  std::set<int> shards;
  for (const core::Dataset& ds : all) {
    if (const nlohmann::json* s = Field(ds, "shard"); s && s->is_object()) shards.insert(s->value("index", 0));
    if (const nlohmann::json* m = Field(ds, "merged"); m && m->is_object() && m->contains("shards"))
      for (const nlohmann::json& s : (*m)["shards"]) shards.insert(s.get<int>());
  }
  info.provenance.erase("shard");
  info.provenance["merged"] = {{"shard_count", shard_count},
                               {"shards", std::vector<int>(shards.begin(), shards.end())},
                               {"date", Now()}};

  // 4. copy: a new output is built beside it and renamed into place when complete
  const std::string build_dir = out_exists ? config.out : config.out + ".merging";
  {
    core::DatasetWriter writer(build_dir, info);
    std::vector<std::pair<int, std::pair<size_t, size_t>>> todo;
    for (const auto& entry : source)
      if (!writer.Has(entry.first)) todo.push_back(entry);
    core::ProgressBar bar("merge", todo.size(), config.quiet);
    for (const auto& [id, where] : todo) {
      const core::Dataset& ds = all[where.first];
      const core::EpisodeMeta& m = ds.metas[where.second];
      core::Episode e = core::LoadEpisode(ds, m);  // validated on the way
      if (!m.video.empty())
        core::WriteFileAtomic((fs::path(build_dir) / m.video).string(),
                              core::ReadFile((fs::path(ds.dir) / m.video).string()));
      e.video = m.video;
      writer.Write(e);
      ++summary.added;
      bar.Tick();
    }
    summary.episodes = static_cast<int>(writer.episodes().size());
  }
  if (!out_exists) {
    std::error_code ec;
    fs::rename(build_dir, config.out, ec);
    if (ec) throw Error("merge: cannot rename " + build_dir + " to " + config.out + ": " + ec.message());
  }
  summary.completeness = CheckCompleteness(core::OpenDataset(config.out));
  return summary;
}

}  // namespace fdb::bench
