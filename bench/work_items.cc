#include "bench/work_items.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/closed_loop.h"
#include "bench/cluster.h"
#include "bench/merge.h"
#include "bench/paper.h"
#include "core/error.h"
#include "sim/registry.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// what a shard item carries of a collection (jobs and quiet are the rank's own)
constexpr auto kCollectFields = [](auto& c, auto&& v) {
  v("suite", c.suite);
  v("tasks", c.tasks);
  v("policy", c.policy);
  v("episodes_per_task", c.episodes_per_task);
  v("seed", c.seed);
  v("video_per_task", c.video_per_task);
  v("video_tasks", c.video_tasks);
  v("video_size", c.video_size);
  v("embed_dim", c.embed_dim);
  v("layers", c.layers);
  v("policy_file", c.policy_file);
  v("images", c.images);
  v("shard_index", c.shard.index);
  v("shard_count", c.shard.count);
  v("out", c.out);
};

void Execute(const cluster::Item& item, int jobs) {
  if (item.kind == "fit") return RunFitItem(item.spec, jobs);
  if (item.kind == "closed-loop-episodes") return RunClosedLoopEpisodesItem(item.spec, jobs);
  if (item.kind == "collect") {
    CollectConfig c;
    FromSpec(item.spec, c, kCollectFields);
    c.jobs = jobs;
    c.quiet = true;
    Collect(c);
    return;
  }
  throw Error("unknown work item kind '" + item.kind + "'");
}

}  // namespace

CollectSummary CollectOverRanks(const CollectConfig& config) {
  if (!cluster::Active() || config.shard.count > 1 || fs::exists(fs::path(config.out) / "dataset.json"))
    return Collect(config);
  const auto start = std::chrono::steady_clock::now();
  const int n = std::max(8, 2 * cluster::Size());
  // the ids this collection holds (as Collect numbers them): shards without one are not run
  std::set<int> held;
  {
    const auto all = sim::SuiteTasks(config.suite);
    for (const sim::Task* t : SelectTasks(all, config.tasks, "collect", config.suite))
      for (int k = 0; k < config.episodes_per_task; ++k) held.insert((t->Id() * config.episodes_per_task + k) % n);
  }
  const std::string root = config.out + ".shards";
  std::vector<cluster::Item> items;
  std::vector<std::string> dirs;
  for (int i = 0; i < n; ++i) {
    if (!held.count(i)) continue;
    CollectConfig c = config;
    c.shard = {i, n};
    c.out = root + "/" + std::to_string(i) + "-of-" + std::to_string(n);
    dirs.push_back(c.out);
    // the shards hold the same number of episodes to within one: equal expected cost
    items.push_back({"collect", ToSpec(c, kCollectFields), "collect " + config.suite + "/" + config.policy + " shard " +
                                                    std::to_string(i) + "/" + std::to_string(n),
                     1.0});
  }
  if (!config.quiet)
    std::fprintf(stderr, "cluster: collecting %s as %d shards over %d ranks\n", config.out.c_str(), n, cluster::Size());
  cluster::RunItems(items, [&](const cluster::Item& it) { Execute(it, config.jobs); });
  MergeConfig m;
  m.inputs = dirs;
  m.out = config.out;
  m.quiet = true;
  const MergeSummary ms = Merge(m);
  fs::remove_all(root);
  CollectSummary s = Collect(config);  // every episode is there: checks the folder and counts
  s.collected = ms.added;
  std::error_code ec;  // the shards wrote the videos
  for (const auto& f : fs::directory_iterator(fs::path(config.out) / "videos", ec))
    s.videos += f.path().extension() == ".mp4";
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

int ServeWorkItems(int jobs) {
  return cluster::Serve([&](const cluster::Item& it) { Execute(it, jobs); });
}

}  // namespace fdb::bench
