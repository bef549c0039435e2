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
#include "nn/threads.h"
#include "policies/learned/learned_policy.h"
#include "policies/registry.h"
#include "policies/policy.h"
#include "sim/registry.h"
#include "sim/remaining_plan.h"
#include "sim/render.h"

namespace fdb::bench {

uint64_t DemoSeed(uint64_t seed, const std::string& suite, const std::string& task, int attempt) {
  return core::StreamKey(seed, "demo/" + suite + "/" + task, static_cast<uint64_t>(attempt));
}

uint64_t HandoffDemoSeed(uint64_t seed, const std::string& suite, const std::string& task, int attempt) {
  return core::StreamKey(seed, "demo-handoff/" + suite + "/" + task, static_cast<uint64_t>(attempt));
}

namespace {

constexpr const char* kPolicy = "scripted";
constexpr int kAttemptsPerDemo = 4;         // give up on a task after 4N attempts
constexpr int kAttemptsPerHandoffDemo = 8;  // hand-off: leave it short after 8N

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
  if (!sim::ValidSamples(c.image_samples)) {
    throw Error("demos: --image-samples must be in [0, " + std::to_string(sim::kMaxSamples) + "], got " +
                std::to_string(c.image_samples));
  }
  if (c.handoff_policy.empty()) {
    if (!c.handoff_policy_file.empty() || c.handoff_min != 0 || c.handoff_max != 0)
      throw Error("demos: --handoff-policy-file and --handoff-steps need --handoff-policy");
    return;
  }
  if (c.handoff_policy == kPolicy)
    throw Error("demos: --handoff-policy must be another policy than the scripted expert");
  if (c.handoff_min < 0 || c.handoff_max < c.handoff_min)
    throw Error("demos: --handoff-steps LO,HI needs 0 <= LO <= HI, got " + std::to_string(c.handoff_min) + "," +
                std::to_string(c.handoff_max));
}

// the hand-off's first steps: k of attempt a, uniform in [min, max]
int HandoffStep(const DemosConfig& c, const std::string& task, int attempt) {
  core::Rng rng(c.seed, "handoff/" + c.suite + "/" + task, static_cast<uint64_t>(attempt));
  return rng.UniformInt(c.handoff_min, c.handoff_max);
}

// the expert, asking for the observation images it does not itself look at, so that the
// rollout records what a learned policy will see
class WithImages final : public policies::Policy {
 public:
  WithImages(std::unique_ptr<policies::Policy> inner, int size, int samples)
      : inner_(std::move(inner)), size_(size), samples_(samples) {}
  std::string Name() const override { return inner_->Name(); }
  int EmbedDim() const override { return inner_->EmbedDim(); }
  int ActionDim() const override { return inner_->ActionDim(); }
  int NumSamples() const override { return inner_->NumSamples(); }
  int Horizon() const override { return inner_->Horizon(); }
  int NumLayers() const override { return inner_->NumLayers(); }
  int ImageSize() const override { return size_; }
  int ImageSamples() const override { return samples_; }
  void Reset(const sim::Task& task, uint64_t seed) override { inner_->Reset(task, seed); }
  policies::PolicyOutput Act(const sim::Observation& obs) override { return inner_->Act(obs); }

 private:
  std::unique_ptr<policies::Policy> inner_;
  int size_, samples_;
};

// A hand-off attempt's driver: the policy until HandOff(), then the expert. Its outputs have
// the expert's shapes (the dataset is the expert's): the policy's steps record its action
// and a zero embedding, and are cut from the demonstration anyway.
class HandoffPolicy final : public policies::Policy {
 public:
  // the images are the demonstrations' (size, samples); a learned hand-off policy was checked
  // to see the same before any attempt
  HandoffPolicy(std::unique_ptr<policies::Policy> policy, std::unique_ptr<policies::Policy> expert, int size,
                int samples)
      : policy_(std::move(policy)), expert_(std::move(expert)), size_(size), samples_(samples) {}
  int ImageSamples() const override { return samples_; }
  std::string Name() const override { return expert_->Name(); }
  int EmbedDim() const override { return expert_->EmbedDim(); }
  int ActionDim() const override { return expert_->ActionDim(); }
  int ImageSize() const override { return size_; }
  void Reset(const sim::Task& task, uint64_t seed) override {
    policy_->Reset(task, seed);
    expert_on_ = false;
  }
  // the expert takes over with what is left of the plan (`remaining` must outlive the episode)
  void HandOff(const sim::Task& remaining, uint64_t seed) {
    expert_->Reset(remaining, seed);
    expert_on_ = true;
  }
  policies::PolicyOutput Act(const sim::Observation& obs) override {
    if (expert_on_) return expert_->Act(obs);
    policies::PolicyOutput out;
    out.action = policy_->Act(obs).action;
    out.embedding.assign(static_cast<size_t>(EmbedDim()), 0.0f);
    return out;
  }

 private:
  std::unique_ptr<policies::Policy> policy_, expert_;
  int size_, samples_;
  bool expert_on_ = false;
};

// the episode from step k on, for an episode of the expert's shapes (no layers, samples or
// token statistics)
void DropLeadingSteps(core::Episode& e, int k) {
  FDB_CHECK(k >= 0 && k < e.length && !e.layers && !e.samples && !e.token_prob && !e.sample_stats);
  const int n = e.length - k;
  e.embeddings = core::MatrixF(e.embeddings.bottomRows(n));
  e.actions = core::MatrixF(e.actions.bottomRows(n));
  if (e.proprio) e.proprio = core::MatrixF(e.proprio->bottomRows(n));
  if (e.images) {
    const size_t frame = e.images->data.size() / static_cast<size_t>(e.length);
    e.images->data.erase(e.images->data.begin(), e.images->data.begin() + static_cast<std::ptrdiff_t>(frame * size_t(k)));
    e.images->shape[0] = n;
  }
  e.length = n;
}

struct WorkerState {
  std::map<int, std::unique_ptr<sim::Environment>> envs;
  std::map<int, std::unique_ptr<sim::Renderer>> renderers;
  std::unique_ptr<policies::Policy> policy;
  std::unique_ptr<HandoffPolicy> handoff;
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
  bool exhausted = false;                   // hand-off: attempts ran out, left short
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
  const bool handoff = !config.handoff_policy.empty();
  policies::PolicyConfig hconfig;
  hconfig.embed_dim = policies::DefaultEmbedDim(config.handoff_policy);
  hconfig.weights = config.handoff_policy_file;

  // a rerun must use the settings the existing demos were made with
  nlohmann::json prov = MakeProvenance("demos", config.seed);
  prov["per_task"] = config.per_task;
  prov["noise"] = config.noise;
  prov["image_size"] = config.image_size;
  if (config.image_samples != sim::kSceneSamples) prov["image_samples"] = config.image_samples;
  if (handoff) {
    // the policy handed over from, checked here before any episode runs: its suite, its images
    auto p = policies::MakePolicy(config.handoff_policy, hconfig);
    if (p->ImageSize() != 0 && p->ImageSize() != config.image_size)
      throw Error("demos: --handoff-policy " + config.handoff_policy + " sees " + std::to_string(p->ImageSize()) +
                  " px images, not --image-size " + std::to_string(config.image_size));
    if (p->ImageSize() != 0 && p->ImageSamples() != config.image_samples)
      throw Error("demos: --handoff-policy " + config.handoff_policy + " was trained on images of " +
                  std::to_string(p->ImageSamples()) + " multisamples (-1: the scene's), not --image-samples " +
                  std::to_string(config.image_samples));
    p->Reset(*tasks.front(), 0);  // a learned policy of another suite refuses here
    nlohmann::json h = {{"policy", config.handoff_policy}, {"steps", {config.handoff_min, config.handoff_max}}};
    if (const auto* lp = dynamic_cast<const policies::learned::LearnedPolicy*>(p.get()))
      h["weights_hash"] = lp->WeightsHash();
    prov["handoff"] = h;
  }
  const std::filesystem::path manifest = std::filesystem::path(config.out) / "dataset.json";
  if (std::filesystem::exists(manifest)) {
    const core::Dataset old = core::OpenDataset(config.out);
    for (const char* key : {"command", "seed", "per_task", "noise", "image_size", "image_samples", "handoff"}) {
      const nlohmann::json& p = old.info.provenance;
      const nlohmann::json none;
      const nlohmann::json& was = p.contains(key) ? p[key] : none;
      const nlohmann::json& asked = prov.contains(key) ? prov[key] : none;
      if (was != asked) {
        throw Error(manifest.string() + ": provenance." + key + ": the existing dataset has " +
                    (was.is_null() ? std::string("none") : was.dump()) + " but this run asks for " +
                    (asked.is_null() ? std::string("none") : asked.dump()) +
                    " (use another --out, or the same settings to resume)");
      }
    }
  }
  auto attempt_seed = [&](const sim::Task& t, int a) {
    return handoff ? HandoffDemoSeed(config.seed, config.suite, t.Name(), a)
                   : DemoSeed(config.seed, config.suite, t.Name(), a);
  };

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

  const int n = config.per_task,
            max_attempts = (handoff ? kAttemptsPerHandoffDemo : kAttemptsPerDemo) * config.per_task;
  std::vector<std::unique_ptr<TaskState>> states;
  int already = 0;
  for (const sim::Task* t : tasks) {
    auto s = std::make_unique<TaskState>();
    s->task = t;
    for (int a = 0; a < max_attempts; ++a) {
      s->attempt_of_seed[attempt_seed(*t, a)] = a;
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

  // the workers are the parallelism: a hand-off policy's products run on one thread each
  const nn::ScopedThreads one_thread(1);
  core::ThreadPool pool(config.jobs);
  std::vector<WorkerState> workers(pool.size());
  core::ProgressBar bar("demos " + config.suite, tasks.size() * static_cast<size_t>(n),
                        config.quiet);
  bar.Tick(static_cast<size_t>(already));
  std::atomic<int> written{0}, attempts{0}, successes{0}, policy_done{0};
  std::vector<std::string> short_tasks;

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
      if (s.next_index >= n || s.exhausted) continue;
      if (s.next_attempt >= max_attempts && handoff) {
        // every attempt launched has been folded in (the last wave's advance)
        if (s.frontier < s.next_attempt) continue;
        s.exhausted = true;
        short_tasks.push_back(s.task->Name() + ": " + std::to_string(s.next_index) + " of " + std::to_string(n));
        continue;
      }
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
        all_done = all_done && (sp->next_index >= n || sp->exhausted);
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
      if (!renderer) {
        renderer = sim::MakeOsMesaRenderer(env->RenderModel(), config.image_size, config.image_size,
                                           config.image_samples);
      }
      RolloutOptions options;
      options.camera_renderer = renderer.get();
      options.action_noise = config.noise;
      options.noise_key = core::StreamKey(config.seed, "dart/" + config.suite + "/" + task.Name(),
                                          static_cast<uint64_t>(job.attempt));
      const uint64_t seed = attempt_seed(task, job.attempt);
      core::Episode e;
      if (!handoff) {
        if (!ws.policy) {
          ws.policy = std::make_unique<WithImages>(policies::MakePolicy(kPolicy, pconfig), config.image_size,
                                                   config.image_samples);
        }
        e = RunEpisode(*env, *ws.policy, 0, seed, options, -1);  // sampled start
      } else {
        if (!ws.handoff) {
          ws.handoff = std::make_unique<HandoffPolicy>(policies::MakePolicy(config.handoff_policy, hconfig),
                                                       policies::MakePolicy(kPolicy, pconfig), config.image_size,
                                                       config.image_samples);
        }
        const int k = HandoffStep(config, task.Name(), job.attempt);
        options.noise_from_step = k;
        EpisodeStepper stepper(*env, *ws.handoff, 0, seed, options, -1);  // sampled start
        std::optional<sim::RemainingPlanTask> remaining;
        while (!stepper.done()) {
          if (stepper.step() == k) {
            remaining.emplace(stepper.task(), stepper.tracker().AchievedPrefix(stepper.task().Plan()));
            ws.handoff->HandOff(*remaining, seed);
          }
          stepper.Act();
          stepper.Execute();
        }
        e = stepper.Finish();
        if (e.success && e.length <= k) {
          policy_done.fetch_add(1);
          e.success = false;  // the policy finished alone: no expert part to learn from
        } else if (e.success) {
          DropLeadingSteps(e, k);
        }
      }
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
  summary.policy_done = policy_done.load();
  summary.short_tasks = short_tasks;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace fdb::bench
