#include "bench/collect.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <memory>
#include <ostream>
#include <sstream>

#include "bench/merge.h"
#include "bench/provenance.h"
#include "bench/rollout.h"
#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "nn/threads.h"
#include "policies/learned/learned_policy.h"
#include "policies/policy.h"
#include "policies/registry.h"
#include "sim/init_states.h"
#include "sim/registry.h"

namespace fdb::bench {

uint64_t EpisodeSeed(uint64_t seed, const std::string& suite, const std::string& task, int k) {
  return core::StreamKey(seed, "episode/" + suite + "/" + task, static_cast<uint64_t>(k));
}

std::vector<std::string> WriteInitStates(const std::vector<std::string>& suites, int count,
                                         uint64_t seed, const std::string& out_dir) {
  if (count < 1) throw Error("init-states: --count must be >= 1");
  std::vector<std::string> written;
  for (const std::string& suite : suites) {
    for (const auto& task : sim::SuiteTasks(suite)) {
      std::vector<uint64_t> seeds;
      for (int k = 0; k < count; ++k) seeds.push_back(EpisodeSeed(seed, suite, task->Name(), k));
      sim::InitStates states = sim::SampleTaskInitStates(*task, seeds);
      states.seed = seed;
      const std::string path = out_dir + "/" + sim::InitStatesFile(*task);
      std::filesystem::create_directories(std::filesystem::path(path).parent_path());
      core::WriteFileAtomic(path, sim::InitStatesToJson(states, *task));
      written.push_back(path);
    }
  }
  return written;
}

Shard ParseShard(const std::string& text, const std::string& option) {
  const auto bad = [&] {
    return Error(option + ": '" + text + "' is not I/N with 0 <= I < N (e.g. 0/4 ... 3/4)");
  };
  const size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) throw bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  const auto digits = [](const std::string& s) {
    return s.size() <= 6 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) throw bad();
  Shard s{std::atoi(a.c_str()), std::atoi(b.c_str())};
  if (s.count < 1 || s.index >= s.count) throw bad();
  return s;
}

namespace {

void Validate(const CollectConfig& c) {
  if (c.out.empty()) throw Error("collect: --out is required");
  if (c.episodes_per_task <= 0) throw Error("collect: --episodes must be positive");
  if (c.jobs <= 0) throw Error("collect: --jobs must be positive");
  if (c.video_per_task < 0) throw Error("collect: --video must be non-negative");
  if (c.embed_dim < 0) throw Error("collect: --embed-dim must be positive");
  if (c.video_size < 16 || c.video_size > 512) throw Error("collect: --video-size must be in [16, 512]");
  if (c.shard.count < 1 || c.shard.index < 0 || c.shard.index >= c.shard.count)
    throw Error("collect: --shard must be I/N with 0 <= I < N");
}

// A rerun into an existing folder must continue the same collection: the same seed and shard
// (the dataset writer checks suite, policy and dimensions); a new episode count only where every
// stored episode keeps its task and index (ids are task * episodes_per_task + k); the tasks
// recorded become those of both runs. Adjusts `prov` accordingly; throws fdb::Error.
void CheckResume(const std::string& out, nlohmann::json& prov) {
  const std::string manifest = out + "/dataset.json";
  if (!std::filesystem::exists(manifest)) return;
  const core::Dataset old = core::OpenDataset(out);
  const nlohmann::json& have = old.info.provenance;
  auto text = [](const nlohmann::json& j, const char* key) {
    const auto it = j.find(key);
    return it == j.end() ? std::string("(none)") : it->dump();
  };
  for (const char* key : {"seed", "shard"}) {
    if (text(have, key) != text(prov, key))
      throw Error("collect: " + manifest + ": provenance." + key + ": the existing dataset has " +
                  text(have, key) + " but this run asks for " + text(prov, key) + " (use another --out)");
  }
  if (!have.contains("episodes_per_task")) return;  // collected before it was recorded
  const int was = have["episodes_per_task"].get<int>(), now = prov["episodes_per_task"].get<int>();
  for (const core::EpisodeMeta& m : old.metas) {
    const int k = m.id - m.task * was;
    if (m.task * now + k != m.id || k >= now)
      throw Error("collect: " + manifest + ": provenance.episodes_per_task: the existing dataset has " +
                  std::to_string(was) + " but this run asks for " + std::to_string(now) + ", which renumbers episode " +
                  std::to_string(m.id) + " of task " + std::to_string(m.task) + " (use another --out)");
  }
  std::set<int> tasks;
  for (const nlohmann::json& t : have.value("task_ids", nlohmann::json::array())) tasks.insert(t.get<int>());
  for (const nlohmann::json& t : prov["task_ids"]) tasks.insert(t.get<int>());
  prov["task_ids"] = std::vector<int>(tasks.begin(), tasks.end());
}

// what one worker keeps between episodes: an environment, a policy and a renderer per task
struct WorkerState {
  std::map<int, std::unique_ptr<sim::Environment>> envs;
  std::map<int, std::unique_ptr<sim::Renderer>> renderers;         // video
  std::map<int, std::unique_ptr<sim::Renderer>> camera_renderers;  // the policy's cameras
  std::unique_ptr<policies::Policy> policy;
};

}  // namespace

std::vector<const sim::Task*> SelectTasks(const std::vector<std::unique_ptr<sim::Task>>& all,
                                          const std::vector<int>& ids, const std::string& command,
                                          const std::string& suite) {
  std::vector<const sim::Task*> tasks;
  if (ids.empty()) {
    for (const auto& t : all) tasks.push_back(t.get());
    return tasks;
  }
  for (int id : ids) {
    auto it = std::find_if(all.begin(), all.end(), [&](const auto& t) { return t->Id() == id; });
    if (it == all.end()) {
      std::string known;
      for (const auto& t : all) {
        if (!known.empty()) known.push_back(',');
        known.append(std::to_string(t->Id()));
      }
      throw Error(command + ": suite " + suite + " has no task " + std::to_string(id) + " (its tasks: " + known + ")");
    }
    tasks.push_back(it->get());
  }
  return tasks;
}

CollectSummary Collect(const CollectConfig& config) {
  Validate(config);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<sim::Task>> all = sim::SuiteTasks(config.suite);
  const std::vector<const sim::Task*> tasks = SelectTasks(all, config.tasks, "collect", config.suite);
  policies::PolicyConfig pconfig;
  pconfig.embed_dim =
      config.embed_dim > 0 ? config.embed_dim : policies::DefaultEmbedDim(config.policy);
  pconfig.layers = config.layers;
  pconfig.weights = config.policy_file;
  if (!config.policy_file.empty() && !policies::IsLearnedPolicy(config.policy))
    throw Error("collect: --policy-file is for the learned policies, not '" + config.policy + "'");
  const std::string trained_for = policies::PolicySuite(config.policy);
  if (!trained_for.empty() && trained_for != config.suite)
    throw Error("collect: policy " + config.policy + " is trained for suite " + trained_for + ", not " +
                config.suite);
  auto probe = policies::MakePolicy(config.policy, pconfig);  // validates the name early

  // MuJoCo scenes are loaded once and shared read-only by the workers (null for Bullet tasks)
  std::map<int, std::unique_ptr<sim::Scene>> scenes;
  for (const sim::Task* t : tasks) scenes[t->Id()] = sim::MakeScene(*t);

  core::DatasetInfo info;
  info.suite = config.suite;
  info.policy = config.policy;
  info.embed_dim = probe->EmbedDim();
  info.action_dim = probe->ActionDim();
  info.control_hz = tasks.front()->ControlHz();
  for (const auto& t : all) info.tasks.push_back({t->Id(), t->Name(), t->Instruction()});
  if (config.images && probe->ImageSize() > 0) info.cameras = sim::ObservationCameras();
  info.provenance = MakeProvenance("collect", config.seed);
  // what the collection promises to hold (fdbench info reports missing episodes, merge checks)
  info.provenance["episodes_per_task"] = config.episodes_per_task;
  std::vector<int> task_ids;
  for (const sim::Task* t : tasks) task_ids.push_back(t->Id());
  info.provenance["task_ids"] = task_ids;
  if (config.shard.count > 1)
    info.provenance["shard"] = {{"index", config.shard.index}, {"count", config.shard.count}};
  if (const auto* lp = dynamic_cast<const policies::learned::LearnedPolicy*>(probe.get())) {
    // which weights drove the rollouts: the file and its content hash
    info.provenance["policy_weights"] =
        config.policy_file.empty() ? policies::ShippedWeights(config.policy) : config.policy_file;
    info.provenance["policy_weights_hash"] = lp->WeightsHash();
  }
  CheckResume(config.out, info.provenance);
  core::DatasetWriter writer(config.out, info);

  struct Job {
    const sim::Task* task;
    int k, id;
  };
  std::vector<Job> jobs;
  for (const sim::Task* t : tasks) {
    for (int k = 0; k < config.episodes_per_task; ++k) {
      const int id = t->Id() * config.episodes_per_task + k;
      if (config.shard.Holds(id) && !writer.Has(id)) jobs.push_back({t, k, id});
    }
  }

  core::ThreadPool pool(std::min<int>(config.jobs, std::max<size_t>(jobs.size(), 1)));
  std::vector<WorkerState> workers(pool.size());
  std::vector<RolloutTimes> times(pool.size());
  // the workers are the parallelism: a learned policy's products run on one thread each
  // (OpenMP teams inside every worker oversubscribe the cores and spin; the bits do not
  // depend on the thread count)
  const nn::ScopedThreads one_thread(1);
  core::ProgressBar bar("collect " + config.policy, jobs.size(), config.quiet);
  std::atomic<int> done{0}, successes{0}, videos{0};
  pool.ParallelFor(jobs.size(), [&](size_t i, int w) {
    const Job& job = jobs[i];
    WorkerState& ws = workers[w];
    auto& env = ws.envs[job.task->Id()];
    if (!env) env = sim::MakeEnvironment(*job.task, scenes.at(job.task->Id()).get());
    if (!ws.policy) ws.policy = policies::MakePolicy(config.policy, pconfig);
    const uint64_t seed = EpisodeSeed(config.seed, config.suite, job.task->Name(), job.k);

    RolloutOptions options;
    options.record_images = config.images;
    options.times = &times[w];
    options.camera_renderer = WorkerCameraRenderer(ws.camera_renderers, *env, *ws.policy);
    std::unique_ptr<sim::VideoWriter> video;
    const std::string video_rel = core::DatasetWriter::VideoPath(job.id);
    const bool video_task = config.video_tasks.empty() ||
                            std::find(config.video_tasks.begin(), config.video_tasks.end(),
                                      job.task->Id()) != config.video_tasks.end();
    if (job.k < config.video_per_task && video_task) {
      auto& r = ws.renderers[job.task->Id()];
      if (!r) r = sim::MakeOsMesaRenderer(env->RenderModel(), config.video_size, config.video_size);
      video = std::make_unique<sim::VideoWriter>(config.out + "/" + video_rel, config.video_size,
                                                 config.video_size, job.task->ControlHz());
      options.renderer = r.get();
      options.video = video.get();
    }
    core::Episode e = RunEpisode(*env, *ws.policy, job.id, seed, options, job.k);  // stored start k
    if (video) {
      video->Close();
      e.video = video_rel;
      videos.fetch_add(1);
    }
    writer.Write(e);
    if (e.success) successes.fetch_add(1);
    const int n = done.fetch_add(1) + 1;
    std::ostringstream status;
    status << "success " << std::fixed << std::setprecision(0)
           << 100.0 * successes.load() / n << "%";
    bar.SetStatus(status.str());
    bar.Tick();
  });

  CollectSummary s;
  s.collected = done.load();
  s.episodes = static_cast<int>(writer.episodes().size());
  for (const core::EpisodeMeta& m : writer.episodes()) s.successes += m.success ? 1 : 0;
  s.videos = videos.load();
  for (const RolloutTimes& t : times) s.times.Add(t);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

void PrintInfo(const core::Dataset& ds, std::ostream& out) {
  struct Row {
    int n = 0, succ = 0, videos = 0, failures_with_onset = 0;
    int min_len = 1 << 30, max_len = 0;
    double sum_len = 0;
  };
  std::map<int, Row> rows;
  for (const core::EpisodeMeta& m : ds.metas) {
    Row& r = rows[m.task];
    ++r.n;
    r.succ += m.success;
    r.videos += !m.video.empty();
    r.failures_with_onset += (!m.success && m.onset_step.has_value());
    r.min_len = std::min(r.min_len, m.length);
    r.max_len = std::max(r.max_len, m.length);
    r.sum_len += m.length;
  }
  out << "dataset   " << ds.dir << "\n"
      << "suite     " << ds.info.suite << "    policy " << ds.info.policy << "\n"
      << "dims      embedding d=" << ds.info.embed_dim << "  action A=" << ds.info.action_dim
      << "  control " << ds.info.control_hz << " Hz\n"
      << "episodes  " << ds.metas.size() << "\n";
  // demonstrations: camera images and proprioception (the shape of the first episode's)
  int with_images = 0, with_proprio = 0;
  const core::EpisodeMeta* first_images = nullptr;
  const core::EpisodeMeta* first_proprio = nullptr;
  for (const core::EpisodeMeta& m : ds.metas) {
    with_images += m.has_images;
    with_proprio += m.has_proprio;
    if (m.has_images && !first_images) first_images = &m;
    if (m.has_proprio && !first_proprio) first_proprio = &m;
  }
  if (first_images) {
    const core::Episode e = core::LoadEpisode(ds, *first_images);
    const std::vector<int64_t>& sh = e.images->shape;
    std::string cameras;
    for (const std::string& c : ds.info.cameras) cameras += (cameras.empty() ? "" : ", ") + c;
    out << "images    [T, " << sh[1] << ", " << sh[2] << ", " << sh[3] << ", " << sh[4]
        << "] uint8 in " << with_images << " episodes; cameras " << cameras << "\n";
  }
  if (first_proprio) {
    const core::Episode e = core::LoadEpisode(ds, *first_proprio);
    out << "proprio   [T, " << e.proprio->cols() << "] float32 in " << with_proprio
        << " episodes\n";
  }
  out << "\n";
  out << std::left << std::setw(6) << "task" << std::setw(44) << "name" << std::right
      << std::setw(6) << "n" << std::setw(9) << "success" << std::setw(8) << "len"
      << std::setw(6) << "min" << std::setw(6) << "max" << std::setw(7) << "video" << "\n";
  int total = 0, total_succ = 0;
  for (const auto& [task, r] : rows) {
    std::string name = "?";
    for (const core::TaskInfo& t : ds.info.tasks) {
      if (t.id == task) name = t.name;
    }
    out << std::left << std::setw(6) << task << std::setw(44) << name.substr(0, 43) << std::right
        << std::setw(6) << r.n << std::setw(8) << std::fixed << std::setprecision(1)
        << 100.0 * r.succ / r.n << "%" << std::setw(8) << std::setprecision(1)
        << r.sum_len / r.n << std::setw(6) << r.min_len << std::setw(6) << r.max_len
        << std::setw(7) << r.videos << "\n";
    total += r.n;
    total_succ += r.succ;
  }
  if (total > 0) {
    out << "\nall tasks: " << total << " episodes, success " << std::fixed
        << std::setprecision(1) << 100.0 * total_succ / total << "%\n";
  }
  // what the collection promised (collect records it): missing episodes and their shards
  const Completeness c = CheckCompleteness(ds);
  if (c.known) {
    out << "complete  " << c.expected.size() - c.missing.size() << " of " << c.expected.size()
        << " expected episodes";
    if (c.missing.empty()) {
      out << "\n";
    } else {
      std::map<int, int> by_shard;
      for (int id : c.missing) ++by_shard[id % c.shard_count];
      out << "; MISSING " << c.missing.size() << " (ids";
      for (size_t i = 0; i < std::min<size_t>(c.missing.size(), 12); ++i) out << " " << c.missing[i];
      out << (c.missing.size() > 12 ? " ...)" : ")");
      if (c.shard_count > 1) {
        out << " of shard";
        for (const auto& [shard, n] : by_shard) out << " " << shard << "/" << c.shard_count << " (" << n << ")";
        out << ": rerun `fdbench collect ... --shard I/" << c.shard_count
            << "` for those shards and merge them in again";
      }
      out << "\n";
    }
  }
}

}  // namespace fdb::bench
