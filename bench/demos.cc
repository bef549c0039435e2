#include "bench/demos.h"

#include "bench/collect.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "bench/provenance.h"
#include "bench/rollout.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "policies/registry.h"
#include "policies/policy.h"
#include "sim/registry.h"
#include "sim/render.h"

namespace fdb::bench {

uint64_t DemoSeed(uint64_t seed, const std::string& suite, const std::string& task, int attempt) {
  return core::StreamKey(seed, "demo/" + suite + "/" + task, static_cast<uint64_t>(attempt));
}

namespace {

constexpr const char* kPolicy = "scripted";
constexpr int kAttemptsPerDemo = 4;  // give up on a task after 4N attempts

void Validate(const DemosConfig& c) {
  if (c.out.empty()) throw Error("demos: --out is required");
  if (c.per_task <= 0) throw Error("demos: --per-task must be positive");
  if (c.jobs <= 0) throw Error("demos: --jobs must be positive");
  if (!std::isfinite(c.noise) || c.noise < 0 || c.noise > 1) {
    throw Error("demos: --noise must be in [0, 1], got " + std::to_string(c.noise));
  }
  if (c.image_size < 8 || c.image_size > kMaxImageSize) {
    throw Error("demos: --image-size must be in [8, " + std::to_string(kMaxImageSize) + "], got " +
                std::to_string(c.image_size));
  }
}

// the expert, asking for the observation images it does not itself look at, so that the
// rollout records what a learned policy will see
class WithImages final : public policies::Policy {
 public:
  WithImages(std::unique_ptr<policies::Policy> inner, int size)
      : inner_(std::move(inner)), size_(size) {}
  std::string Name() const override { return inner_->Name(); }
  int EmbedDim() const override { return inner_->EmbedDim(); }
  int ActionDim() const override { return inner_->ActionDim(); }
  int NumSamples() const override { return inner_->NumSamples(); }
  int Horizon() const override { return inner_->Horizon(); }
  int NumLayers() const override { return inner_->NumLayers(); }
  int ImageSize() const override { return size_; }
  void Reset(const sim::Task& task, uint64_t seed) override { inner_->Reset(task, seed); }
  policies::PolicyOutput Act(const sim::Observation& obs) override { return inner_->Act(obs); }

 private:
  std::unique_ptr<policies::Policy> inner_;
  int size_;
};

struct WorkerState {
  std::map<int, std::unique_ptr<sim::Environment>> envs;
  std::map<int, std::unique_ptr<sim::Renderer>> renderers;
  std::unique_ptr<policies::Policy> policy;
};

// one attempt's outcome, kept until every earlier attempt of its task is known
struct Result {
  bool success = false;
  int known_index = -1;                 // >= 0: already on disk as this demo
  std::optional<core::Episode> episode;  // successes run by this run
};

struct TaskState {
  const sim::Task* task = nullptr;
  int next_attempt = 0;  // the first attempt not yet launched
  int frontier = 0;      // the first attempt whose outcome is not yet folded in
  int next_index = 0;    // demos assigned so far (the index of the next success)
  int attempts_run = 0;
  std::map<uint64_t, int> attempt_of_seed;  // seed -> attempt, for the first 4N attempts
  std::map<int, int> known;                 // attempt -> demo index, complete on disk
  std::map<int, Result> pending;            // attempt -> outcome, at or past the frontier
  std::mutex mu;
};

}  // namespace

DemosSummary Demos(const DemosConfig& config) {
  Validate(config);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<sim::Task>> all = sim::SuiteTasks(config.suite);
  const std::vector<const sim::Task*> tasks = SelectTasks(all, config.tasks, "demos", config.suite);
  policies::PolicyConfig pconfig;
  pconfig.embed_dim = policies::DefaultEmbedDim(kPolicy);
  auto probe = policies::MakePolicy(kPolicy, pconfig);

  // a rerun must use the settings the existing demos were made with
  nlohmann::json prov = MakeProvenance("demos", config.seed);
  prov["per_task"] = config.per_task;
  prov["noise"] = config.noise;
  prov["image_size"] = config.image_size;
  const std::filesystem::path manifest = std::filesystem::path(config.out) / "dataset.json";
  if (std::filesystem::exists(manifest)) {
    const core::Dataset old = core::OpenDataset(config.out);
    for (const char* key : {"command", "seed", "per_task", "noise", "image_size"}) {
      const nlohmann::json& p = old.info.provenance;
      if (!p.contains(key) || p[key] != prov[key]) {
        throw Error(manifest.string() + ": provenance." + key + ": the existing dataset has " +
                    (p.contains(key) ? p[key].dump() : std::string("none")) +
                    " but this run asks for " + prov[key].dump() +
                    " (use another --out, or the same settings to resume)");
      }
    }
  }

  std::map<int, std::unique_ptr<sim::Scene>> scenes;
  for (const sim::Task* t : tasks) scenes[t->Id()] = sim::MakeScene(*t);  // null on Bullet

  core::DatasetInfo info;
  info.suite = config.suite;
  info.policy = kPolicy;
  info.embed_dim = probe->EmbedDim();
  info.action_dim = probe->ActionDim();
  info.control_hz = tasks.front()->ControlHz();
  for (const auto& t : all) info.tasks.push_back({t->Id(), t->Name(), t->Instruction()});
  info.cameras = sim::ObservationCameras();
  info.provenance = prov;
  core::DatasetWriter writer(config.out, info);

  const int n = config.per_task, max_attempts = kAttemptsPerDemo * config.per_task;
  std::vector<std::unique_ptr<TaskState>> states;
  int already = 0;
  for (const sim::Task* t : tasks) {
    auto s = std::make_unique<TaskState>();
    s->task = t;
    for (int a = 0; a < max_attempts; ++a) {
      s->attempt_of_seed[DemoSeed(config.seed, config.suite, t->Name(), a)] = a;
    }
    for (const core::EpisodeMeta& m : writer.episodes()) {
      if (m.task != t->Id()) continue;
      const int index = m.id - t->Id() * n;
      auto it = s->attempt_of_seed.find(m.seed);
      if (index < 0 || index >= n || it == s->attempt_of_seed.end() || !m.success) {
        throw Error(config.out + ": episode " + std::to_string(m.id) + " of task " +
                    std::to_string(t->Id()) + " is not a demo of these settings");
      }
      s->known[it->second] = index;
      ++already;
    }
    // the demos 0..k-1 on disk fix the first attempts: resume after the last of them
    std::map<int, int> attempt_of_index;
    for (const auto& [a, i] : s->known) attempt_of_index[i] = a;
    while (attempt_of_index.count(s->next_index)) {
      s->next_attempt = attempt_of_index[s->next_index] + 1;
      ++s->next_index;
    }
    s->frontier = s->next_attempt;
    states.push_back(std::move(s));
  }

  core::ThreadPool pool(config.jobs);
  std::vector<WorkerState> workers(pool.size());
  core::ProgressBar bar("demos " + config.suite, tasks.size() * static_cast<size_t>(n),
                        config.quiet);
  bar.Tick(static_cast<size_t>(already));
  std::atomic<int> written{0}, attempts{0}, successes{0};

  // folds the outcomes at the frontier into demo indices, writing the new demos (s.mu held)
  auto advance = [&](TaskState& s) {
    for (auto it = s.pending.find(s.frontier); it != s.pending.end();
         it = s.pending.find(s.frontier)) {
      Result& r = it->second;
      if (r.known_index >= 0) {
        if (r.known_index != s.next_index) {
          throw Error(config.out + ": demo " + std::to_string(r.known_index) + " of task " +
                      std::to_string(s.task->Id()) + " is attempt " + std::to_string(s.frontier) +
                      ", which is success " + std::to_string(s.next_index) +
                      " in attempt order: the folder mixes runs of other settings");
        }
        ++s.next_index;
      } else if (r.success) {
        if (s.next_index < n) {
          core::Episode& e = *r.episode;
          e.id = s.task->Id() * n + s.next_index;
          writer.Write(e);
          written.fetch_add(1);
          bar.Tick();
        }
        ++s.next_index;
      }
      s.pending.erase(it);
      ++s.frontier;
    }
  };

  struct Job {
    TaskState* state;
    int attempt;
  };
  while (true) {
    // a wave: for each task, as many new attempts as demos it still lacks
    std::vector<Job> jobs;
    for (auto& sp : states) {
      TaskState& s = *sp;
      if (s.next_index >= n) continue;
      if (s.next_attempt >= max_attempts) {
        throw Error("demos: task " + std::to_string(s.task->Id()) + " (" + s.task->Name() +
                    "): only " + std::to_string(s.next_index) + " of " + std::to_string(n) +
                    " demonstrations succeeded in " + std::to_string(max_attempts) +
                    " attempts (noise " + std::to_string(config.noise) + ")");
      }
      int expected = s.next_index;
      while (expected < n && s.next_attempt < max_attempts) {
        const int a = s.next_attempt++;
        auto k = s.known.find(a);
        if (k != s.known.end()) {
          s.pending[a].known_index = k->second;
        } else {
          jobs.push_back({&s, a});
        }
        ++expected;
      }
    }
    if (jobs.empty()) {
      bool all_done = true;
      for (auto& sp : states) {
        std::lock_guard<std::mutex> lock(sp->mu);
        advance(*sp);
        all_done = all_done && sp->next_index >= n;
      }
      if (all_done) break;
      continue;
    }
    pool.ParallelFor(jobs.size(), [&](size_t i, int w) {
      const Job& job = jobs[i];
      TaskState& s = *job.state;
      const sim::Task& task = *s.task;
      WorkerState& ws = workers[w];
      auto& env = ws.envs[task.Id()];
      if (!env) env = sim::MakeEnvironment(task, scenes.at(task.Id()).get());
      auto& renderer = ws.renderers[task.Id()];
      if (!renderer) renderer = sim::MakeOsMesaRenderer(env->RenderModel(), config.image_size, config.image_size);
      if (!ws.policy) {
        ws.policy = std::make_unique<WithImages>(policies::MakePolicy(kPolicy, pconfig),
                                                 config.image_size);
      }
      RolloutOptions options;
      options.camera_renderer = renderer.get();
      options.action_noise = config.noise;
      options.noise_key = core::StreamKey(config.seed, "dart/" + config.suite + "/" + task.Name(),
                                          static_cast<uint64_t>(job.attempt));
      const uint64_t seed = DemoSeed(config.seed, config.suite, task.Name(), job.attempt);
      core::Episode e = RunEpisode(*env, *ws.policy, 0, seed, options, -1);  // sampled start
      attempts.fetch_add(1);
      Result r;
      r.success = e.success;
      if (e.success) {
        successes.fetch_add(1);
        r.episode = std::move(e);
      }
      std::lock_guard<std::mutex> lock(s.mu);
      ++s.attempts_run;
      s.pending[job.attempt] = std::move(r);
      advance(s);
      std::ostringstream status;
      status << "attempts " << attempts.load() << ", success " << std::fixed
             << std::setprecision(0) << 100.0 * successes.load() / attempts.load() << "%";
      bar.SetStatus(status.str());
    });
    for (auto& sp : states) {
      std::lock_guard<std::mutex> lock(sp->mu);
      advance(*sp);
    }
  }

  DemosSummary summary;
  summary.demos = static_cast<int>(writer.episodes().size());
  summary.collected = written.load();
  summary.attempts = attempts.load();
  summary.successes = successes.load();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace fdb::bench
