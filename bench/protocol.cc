#include "bench/protocol.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/random.h"

namespace fdb::bench {

namespace {

template <typename T>
void Shuffle(std::vector<T>& v, core::Rng& rng) {
  for (size_t i = v.size(); i-- > 1;) std::swap(v[i], v[size_t(rng.UniformInt(0, int(i)))]);
}

}  // namespace

std::vector<uint64_t> SplitSeeds(int n) {
  std::vector<uint64_t> s;
  for (int i = 0; i < n; ++i) s.push_back(uint64_t(i));
  return s;
}

Split MakeSplit(const std::vector<const core::Episode*>& episodes, const ProtocolConfig& config,
                uint64_t seed) {
  if (config.seen_tasks < 1 || config.unseen_tasks < 1)
    throw Error("protocol: seen and unseen task counts must be >= 1 (got " +
                std::to_string(config.seen_tasks) + " / " + std::to_string(config.unseen_tasks) + ")");
  if (!(config.train_share > 0) || !(config.calib_share > 0) ||
      config.train_share + config.calib_share >= 1)
    throw Error("protocol: train and calibration shares must be positive and sum below 1");
  std::map<int, std::vector<int>> by_task;  // task -> indices sorted by episode id
  for (size_t i = 0; i < episodes.size(); ++i) by_task[episodes[i]->task].push_back(int(i));
  const int n_tasks = int(by_task.size());
  if (n_tasks != config.seen_tasks + config.unseen_tasks)
    throw Error("protocol: the episodes cover " + std::to_string(n_tasks) + " tasks, but the split asks for " +
                std::to_string(config.seen_tasks) + " seen + " + std::to_string(config.unseen_tasks) +
                " unseen; pass --seen N --unseen M with N + M = " + std::to_string(n_tasks));
  std::vector<int> tasks;
  for (auto& [t, idx] : by_task) {
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return episodes[size_t(a)]->id < episodes[size_t(b)]->id; });
    tasks.push_back(t);
  }
  Split s;
  s.seed = seed;
  core::Rng trng(seed, "protocol/tasks");
  Shuffle(tasks, trng);
  s.seen_tasks.assign(tasks.begin(), tasks.begin() + config.seen_tasks);
  s.unseen_tasks.assign(tasks.begin() + config.seen_tasks, tasks.end());
  std::sort(s.seen_tasks.begin(), s.seen_tasks.end());
  std::sort(s.unseen_tasks.begin(), s.unseen_tasks.end());
  for (int t : s.seen_tasks) {
    std::vector<int> idx = by_task[t];
    const int n = int(idx.size());
    if (n < 3)
      throw Error("protocol: seen task " + std::to_string(t) + " has " + std::to_string(n) +
                  " episodes; the train / calibration / eval split needs at least 3");
    core::Rng erng(seed, "protocol/episodes", uint64_t(t));
    Shuffle(idx, erng);
    int n_train = std::clamp(int(std::lround(config.train_share * n)), 1, n - 2);
    int n_calib = std::clamp(int(std::lround(config.calib_share * n)), 1, n - n_train - 1);
    for (int k = 0; k < n; ++k) {
      auto& dst = k < n_train ? s.train : k < n_train + n_calib ? s.calib : s.eval_seen;
      dst.push_back(idx[size_t(k)]);
    }
  }
  for (int t : s.unseen_tasks)
    for (int i : by_task[t]) s.eval_unseen.push_back(i);
  for (auto* v : {&s.train, &s.calib, &s.eval_seen, &s.eval_unseen}) std::sort(v->begin(), v->end());
  int f = 0;
  for (int i : s.train) f += !episodes[size_t(i)]->success;
  if (f == 0 || f == int(s.train.size()))
    throw Error("protocol: split seed " + std::to_string(seed) + ": the training episodes are all " +
                std::string(f ? "failures" : "successes") + "; both classes are needed");
  return s;
}

nlohmann::json Split::ToJson(const std::vector<const core::Episode*>& episodes) const {
  auto ids = [&](const std::vector<int>& v) {
    std::vector<int> out;
    for (int i : v) out.push_back(episodes[size_t(i)]->id);
    std::sort(out.begin(), out.end());  // canonical: independent of the episodes' order
    return out;
  };
  return {{"seed", seed},           {"seen_tasks", seen_tasks},   {"unseen_tasks", unseen_tasks},
          {"train", ids(train)},    {"calib", ids(calib)},        {"eval_seen", ids(eval_seen)},
          {"eval_unseen", ids(eval_unseen)}};
}

}  // namespace fdb::bench
