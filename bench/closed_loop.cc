#include "bench/closed_loop.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "baselines/registry.h"
#include "bench/cluster.h"
#include "bench/collect.h"
#include "bench/experiment.h"
#include "bench/paper.h"
#include "bench/plot.h"
#include "bench/provenance.h"
#include "bench/rollout.h"
#include "bench/work_items.h"
#include "core/dataset.h"
#include "core/dir_lock.h"
#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "detector/conformal.h"
#include "detector/hide_and_seek.h"
#include "detector/monitor.h"
#include "nn/threads.h"
#include "policies/learned/learned_policy.h"
#include "policies/registry.h"
#include "policies/replay/replay.h"
#include "sim/env.h"
#include "sim/failure.h"
#include "sim/registry.h"
#include "sim/remaining_plan.h"
#include "sim/render.h"
#include "sim/video.h"
#include "sim/scene.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

OnAlarm ParseOnAlarm(const std::string& name) {
  if (name == "stop") return OnAlarm::kStop;
  if (name == "takeover") return OnAlarm::kTakeover;
  if (name == "replan") return OnAlarm::kReplan;
  throw Error("closed-loop: --on-alarm '" + name + "' (stop, takeover, replan)");
}

const char* OnAlarmName(OnAlarm a) {
  switch (a) {
    case OnAlarm::kStop: return "stop";
    case OnAlarm::kTakeover: return "takeover";
    case OnAlarm::kReplan: return "replan";
  }
  return "?";
}

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Irreversible(core::FailureType t) { return t == core::FailureType::kDrop || t == core::FailureType::kCollision; }

// (type, detail) of the irreversible events at or after `step`
std::set<std::pair<int, std::string>> EventsFrom(const sim::FailureTracker& tracker, int step) {
  std::set<std::pair<int, std::string>> out;
  for (const sim::FailureEvent& e : tracker.Events())
    if (e.step >= step && Irreversible(e.type)) out.insert({int(e.type), e.detail});
  return out;
}

// The detector the Monitors load: the given file, calibrated when it has no band, or fitted
// and calibrated on the training data; written to OUT/detector.hns when made here.
struct DetectorChoice {
  std::string path;
  double alpha = 0;
  int input_dim = 0;
  std::vector<std::vector<float>> calib;  // with train_data: the held-out successes' curves
  uint64_t band_seed = 0;
  int window = 0;
  // the sweep's baselines, fitted on the same training episodes
  struct Baseline {
    std::string name, skipped;
    std::unique_ptr<detector::FailureScorer> scorer;
    std::vector<std::vector<float>> calib;
    std::vector<detector::Band> bands;  // per sweep alpha
    std::unique_ptr<std::mutex> mu;     // Score is const but may keep scratch: one caller at a time
  };
  std::vector<Baseline> baselines;
};

detector::Band SweepBand(const std::vector<std::vector<float>>& calib, uint64_t seed, double alpha) {
  detector::BandOptions bo;
  bo.seed = seed;
  bo.small = detector::SmallCalibration::kLargest;
  return detector::FitFunctionalBand(calib, alpha, bo);
}

DetectorChoice PrepareDetector(const ClosedLoopConfig& c, int embed_dim) {
  DetectorChoice out;
  std::optional<detector::HideAndSeek::Loaded> file;
  if (!c.detector.empty()) {
    file = detector::HideAndSeek::Load(c.detector);
    out.input_dim = file->detector->input_dim();
    if (out.input_dim != embed_dim)
      throw Error(c.detector + ": a detector for " + std::to_string(out.input_dim) + "-dimensional embeddings, policy " +
                  c.policy + " emits " + std::to_string(embed_dim));
    if (file->band && c.train_data.empty()) {
      if (c.alpha && std::abs(*c.alpha - file->band->alpha) > 1e-12)
        throw Error(c.detector + ": its band is calibrated for alpha " + std::to_string(file->band->alpha) +
                    ", not --alpha " + std::to_string(*c.alpha) + " (give --train-data to calibrate another)");
      out.path = c.detector;
      out.alpha = file->band->alpha;
      out.window = file->detector->window();
      return out;
    }
    if (c.train_data.empty())
      throw Error(c.detector + ": the file has no band; give --train-data DIR to calibrate one on its successes outside the training split");
  }
  if (c.train_data.empty()) throw Error("closed-loop: give --detector FILE or --train-data DIR");
  out.alpha = c.alpha.value_or(0.2);
  if (!(out.alpha > 0 && out.alpha < 1)) throw Error("closed-loop: --alpha must be in (0, 1)");
  policies::ReplayOptions ro;
  ro.threads = c.jobs;
  ro.quiet = true;
  const policies::ReplayData rd = policies::LoadReplay(c.train_data, ro);
  const core::DatasetInfo& info = rd.dataset.info;
  const std::string where = (fs::path(c.train_data) / "dataset.json").string();
  if (info.suite != c.suite || info.policy != c.policy)
    throw Error(where + ": calibration data of policy " + info.policy + " on " + info.suite + "; the closed loop runs " +
                c.policy + " on " + c.suite);
  if (info.embed_dim != embed_dim)
    throw Error(where + ": embed_dim " + std::to_string(info.embed_dim) + ", policy " + c.policy + " emits " +
                std::to_string(embed_dim));
  const auto eps = rd.Pointers();
  std::optional<ProtocolConfig> protocol;
  if (c.seen_tasks > 0 || c.unseen_tasks > 0) {
    protocol.emplace();
    protocol->seen_tasks = c.seen_tasks;
    protocol->unseen_tasks = c.unseen_tasks;
  }
  const Split split = EvalSplits(rd.dataset, eps, 1, protocol).front();
  std::vector<const core::Episode*> train;
  for (int i : split.train) train.push_back(eps[size_t(i)]);
  std::unique_ptr<detector::HideAndSeek> fitted;
  const detector::HideAndSeek* h = nullptr;
  if (file) {
    h = file->detector.get();
  } else {
    detector::HnsConfig hc = detector::HnsPreset(DefaultHnsPreset(info));
    if (c.train_epochs > 0) {
      hc.epochs = c.train_epochs;
      hc.warmup_epochs = std::min(hc.warmup_epochs, hc.epochs);
    }
    fitted = std::make_unique<detector::HideAndSeek>(hc);
    detector::FitOptions fo;
    fo.window = hc.window;
    fo.seed = core::StreamKey(split.seed, "fit/hide-and-seek");
    fo.threads = c.jobs;
    fo.quiet = c.quiet;
    fitted->Fit(train, fo);
    h = fitted.get();
  }
  // deployment: the band is calibrated on every success the detector was not trained on (split
  // seed 0's calib, eval-seen and eval-unseen episodes), not the protocol's 10 % calibration set
  std::vector<int> held_out;
  for (const auto* part : {&split.calib, &split.eval_seen, &split.eval_unseen})
    held_out.insert(held_out.end(), part->begin(), part->end());
  std::sort(held_out.begin(), held_out.end());
  std::vector<std::vector<float>> calib;
  for (int i : held_out)
    if (eps[size_t(i)]->success) calib.push_back(h->Score(*eps[size_t(i)]));
  if (calib.empty()) throw Error(where + ": no successes outside split seed 0's training episodes to calibrate the band on");
  out.calib = std::move(calib);
  out.band_seed = core::StreamKey(split.seed, "band/seen");
  const detector::Band band = SweepBand(out.calib, out.band_seed, out.alpha);
  out.path = (fs::path(c.out) / "detector.hns").string();
  h->Save(out.path, band);
  out.input_dim = h->input_dim();
  out.window = h->window();
  for (const std::string& name : c.sweep_methods) {
    DetectorChoice::Baseline b;
    b.name = name;
    b.mu = std::make_unique<std::mutex>();
    b.skipped = baselines::NotApplicableReason(name, *eps.front());
    if (b.skipped.empty()) {
      const auto config = c.sweep_configs.find(name);
      b.scorer = baselines::MakeScorer(name, config == c.sweep_configs.end() ? nlohmann::json(nullptr) : config->second);
      detector::FitOptions fo;
      fo.window = out.window;
      fo.seed = core::StreamKey(split.seed, "fit/" + name);
      fo.threads = c.jobs;
      b.scorer->Fit(train, fo);
      for (int i : held_out)
        if (eps[size_t(i)]->success) b.calib.push_back(b.scorer->Score(*eps[size_t(i)]));
      for (double a : c.sweep_alphas) b.bands.push_back(SweepBand(b.calib, out.band_seed, a));
    }
    out.baselines.push_back(std::move(b));
  }
  return out;
}

struct Worker {
  std::map<int, std::unique_ptr<sim::Environment>> envs, forks;  // per task
  std::map<int, std::unique_ptr<sim::Renderer>> renderers;  // per task, for videos
  // per task, the policy's observation cameras, for the run and every replay of it (a replay
  // used to make its own renderer, each a new GL context and an upload of the scene)
  std::map<int, std::unique_ptr<sim::Renderer>> cameras;
  std::unique_ptr<policies::Policy> policy, replay_policy, expert;
  std::unique_ptr<detector::Monitor> monitor, replay_monitor, sweep_monitor;
  double monitor_seconds = 0;
  int64_t monitor_steps = 0;
  RolloutTimes times;
};

using Clock = std::chrono::steady_clock;

using EventSet = std::set<std::pair<int, std::string>>;

// A replay of an episode's prefix must reach the state the run had at `step` byte for byte.
void CheckReplay(const sim::Environment& replayed, const sim::EnvState& run, int episode, int step) {
  const std::string diff = replayed.Difference(run);
  if (!diff.empty())
    throw Error("closed-loop: episode " + std::to_string(episode) + ": the replay differs from the run at step " +
                std::to_string(step) + " in " + diff + " (the policy is not deterministic in its seed)");
}

// stop / takeover from the copy taken after step `alarm_step`
struct Branch {
  bool success = false, stopped = false;
  int length = 0, expert_steps = 0;
  EventSet events;  // irreversible events from the alarm on
};

// a frame of `env` for the episode's video (no-op without one)
using FrameSink = std::function<void(const sim::Environment& env, const std::string& caption)>;

Branch Intervene(const ClosedLoopConfig& c, Worker& ws, sim::Environment& fork, const sim::Task& task, const sim::EnvState& snap,
                 const sim::FailureTracker& tracker_at_alarm, int alarm_step, uint64_t seed, int length_continue,
                 const FrameSink& frame = nullptr) {
  Branch b;
  fork.Load(snap);
  b.success = fork.Success();
  b.length = alarm_step + 1;
  // an alarm on the episode's last step comes too late: there is nothing left to act on
  if (alarm_step + 1 >= length_continue) return b;
  if (c.on_alarm == OnAlarm::kStop) {
    b.stopped = true;
    if (frame)
      for (int i = 0; i < 20; ++i) frame(fork, "STOPPED at t=" + std::to_string(alarm_step + 1));
    return b;
  }
  sim::FailureTracker tracker = tracker_at_alarm;
  const sim::VariantTask episode_task(task, fork.variant());
  const sim::RemainingPlanTask remaining(episode_task, tracker.AchievedPrefix(episode_task.Plan()));
  if (!ws.expert) ws.expert = policies::MakePolicy("scripted", {});
  ws.expert->Reset(remaining, seed);
  int s = 0;
  for (; s < c.takeover_steps && !b.success; ++s) {
    fork.Step(ws.expert->Act(fork.Observe()).action);
    tracker.Update(fork.failure_view(), alarm_step + 1 + s);
    b.success = fork.Success();
    if (frame) frame(fork, "TAKEOVER (expert) t=" + std::to_string(alarm_step + 2 + s) + (b.success ? " success" : ""));
  }
  b.expert_steps = s;
  b.length = alarm_step + 1 + s;
  b.events = EventsFrom(tracker, alarm_step);
  return b;
}

// the monitored fields and the verdict of an alarmed episode
void Judge(ClosedLoopEpisode& e, OnAlarm a, const Branch& b, const EventSet& after) {
  e.success_monitored = b.success;
  e.length_monitored = b.length;
  e.stopped = b.stopped;
  e.expert_steps = b.expert_steps;
  e.irreversible_after_alarm = int(after.size());
  e.harm_avoided = 0;
  for (const auto& ev : after) e.harm_avoided += b.events.count(ev) == 0;
  if (a == OnAlarm::kStop) {
    e.verdict = e.success_continue ? "unnecessary" : "necessary";
  } else {
    e.verdict = !e.success_continue && e.success_monitored   ? "rescued"
                : e.success_continue && !e.success_monitored ? "harmful"
                                                             : "neutral";
  }
}

void NoAlarm(ClosedLoopEpisode& e) {
  e.success_monitored = e.success_continue;
  e.length_monitored = e.length_continue;
  e.verdict = e.success_continue ? "clean" : "missed";
}

// closed_loop.json's "config": what the run was asked for, with the detector it resolved to
json ConfigJson(const ClosedLoopConfig& c, const DetectorChoice& det) {
  return {{"suite", c.suite},
          {"policy", c.policy},
          {"policy_file", c.policy_file},
          {"episodes_per_task", c.episodes_per_task},
          {"seed", c.seed},
          {"detector", det.path},
          {"train_data", c.train_data},
          {"seen_tasks", c.seen_tasks},
          {"unseen_tasks", c.unseen_tasks},
          {"alpha", det.alpha},
          {"on_alarm", OnAlarmName(c.on_alarm)},
          {"takeover_steps", c.takeover_steps},
          {"max_replans", c.max_replans},
          {"sweep_alphas", c.sweep_alphas},
          {"sweep_methods", c.sweep_methods},
          {"sweep_configs", c.sweep_configs}};
}

}  // namespace

// What every episode of a run shares: the checked config, the tasks and their scenes, the
// detector with its bands and the sweep's baselines, and the key of the episode records.
struct ClosedLoopEpisodes::State {
  ClosedLoopConfig c;
  policies::PolicyConfig pc;
  std::vector<std::unique_ptr<sim::Task>> all;
  std::vector<const sim::Task*> tasks;
  std::unique_ptr<core::DirLock> lock;
  DetectorChoice det;
  std::map<int, std::unique_ptr<sim::Scene>> scenes;
  struct Job {
    const sim::Task* task;
    int k, id;
  };
  std::vector<Job> jobs;
  std::vector<detector::Band> sweep_bands;
  std::string key;
};

namespace {

// One episode's outcome as kept in OUT/episodes/ep_<id>.json: both branches, its point on each
// method's curve at each sweep alpha ([method: Hide-and-Seek, then the baselines][alpha]; a
// skipped baseline's are default), the oracle's, and its timings.
struct EpisodeRecord {
  ClosedLoopEpisode e;
  std::vector<std::vector<ClosedLoopEpisode>> sweep;
  std::optional<ClosedLoopEpisode> oracle;
  double monitor_seconds = 0, policy_seconds = 0;
  int64_t monitor_steps = 0, steps = 0;
  double seconds = 0;  // the episode's wall time in its worker, both branches (fdbench plan)
};

fs::path RecordPath(const ClosedLoopConfig& c, int id) {
  return fs::path(c.out) / "episodes" / ("ep_" + std::to_string(id) + ".json");
}

json RecordJson(const EpisodeRecord& r, const std::string& key) {
  json sweep = json::array();
  for (const auto& per_alpha : r.sweep) {
    json row = json::array();
    for (const ClosedLoopEpisode& x : per_alpha) row.push_back(ToJson(x));
    sweep.push_back(row);
  }
  return {{"key", key},
          {"episode", ToJson(r.e)},
          {"sweep", sweep},
          {"oracle", r.oracle ? ToJson(*r.oracle) : json(nullptr)},
          {"monitor_seconds", r.monitor_seconds},
          {"monitor_steps", r.monitor_steps},
          {"policy_seconds", r.policy_seconds},
          {"steps", r.steps},
          {"seconds", r.seconds}};
}

// The record of job i when one is kept under this run's key; nullopt when none is (missing,
// another key, or unreadable: the episode runs again).
std::optional<EpisodeRecord> LoadRecord(const ClosedLoopEpisodes::State& st, size_t i) {
  const fs::path path = RecordPath(st.c, st.jobs[i].id);
  if (!fs::exists(path)) return std::nullopt;
  try {
    const json j = json::parse(core::ReadFile(path.string()));
    if (j.at("key") != st.key) return std::nullopt;
    EpisodeRecord r;
    r.e = ClosedLoopEpisodeFromJson(j.at("episode"));
    for (const json& row : j.at("sweep")) {
      r.sweep.emplace_back();
      for (const json& x : row) r.sweep.back().push_back(ClosedLoopEpisodeFromJson(x));
    }
    if (!j.at("oracle").is_null()) r.oracle = ClosedLoopEpisodeFromJson(j.at("oracle"));
    r.monitor_seconds = j.at("monitor_seconds").get<double>();
    r.monitor_steps = j.at("monitor_steps").get<int64_t>();
    r.policy_seconds = j.at("policy_seconds").get<double>();
    r.steps = j.at("steps").get<int64_t>();
    r.seconds = j.value("seconds", 0.0);  // records before it was kept: 0
    if (r.e.id != st.jobs[i].id || r.sweep.size() != 1 + st.det.baselines.size()) return std::nullopt;
    for (const auto& row : r.sweep)
      if (row.size() != st.sweep_bands.size()) return std::nullopt;
    if (r.oracle.has_value() != !st.sweep_bands.empty()) return std::nullopt;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

EpisodeRecord RunOneEpisode(const ClosedLoopEpisodes::State& st, size_t i, Worker& ws);

// The records of jobs `which`: the kept ones read, the others run (deterministic whatever
// c.jobs is) and kept, each written whole once its episode and video are done.
std::vector<EpisodeRecord> Records(const ClosedLoopEpisodes::State& st, const std::vector<size_t>& which) {
  const ClosedLoopConfig& c = st.c;
  std::vector<EpisodeRecord> out(which.size());
  std::vector<size_t> run;  // positions in `which`
  for (size_t n = 0; n < which.size(); ++n) {
    if (auto r = LoadRecord(st, which[n])) {
      out[n] = std::move(*r);
    } else {
      run.push_back(n);
    }
  }
  if (run.empty()) return out;
  fs::create_directories(fs::path(c.out) / "episodes");
  if (c.video_per_task > 0) fs::create_directories(fs::path(c.out) / "videos");
  core::ThreadPool pool(std::min<int>(c.jobs, int(run.size())));
  std::vector<Worker> workers(pool.size());
  const nn::ScopedThreads one_thread(1);
  core::ProgressBar bar("closed-loop " + c.policy + " " + OnAlarmName(c.on_alarm), run.size(), c.quiet);
  pool.ParallelFor(run.size(), [&](size_t r, int w) {
    const size_t n = run[r];
    out[n] = RunOneEpisode(st, which[n], workers[w]);
    core::WriteFileAtomic(RecordPath(c, st.jobs[which[n]].id).string(), RecordJson(out[n], st.key).dump(1) + "\n");
    bar.Tick();
  });
  return out;
}

// One episode, both branches, its point on each method's curve at each sweep alpha, and the
// oracle's (ClosedLoopEpisodes::Run's unit of work).
EpisodeRecord RunOneEpisode(const ClosedLoopEpisodes::State& st, size_t i, Worker& ws) {
  const ClosedLoopConfig& c = st.c;
  const policies::PolicyConfig& pc = st.pc;
  const DetectorChoice& det = st.det;
  const std::vector<detector::Band>& sweep_bands = st.sweep_bands;
  const ClosedLoopEpisodes::State::Job& job = st.jobs[i];
  const auto& scenes = st.scenes;
  const auto start = Clock::now();
  EpisodeRecord rec;
  rec.sweep.assign(1 + det.baselines.size(), std::vector<ClosedLoopEpisode>(sweep_bands.size()));
  const double mon0 = ws.monitor_seconds, pol0 = ws.times.policy;
  const int64_t mon_steps0 = ws.monitor_steps, steps0 = ws.times.steps;
  const sim::Scene* scene = scenes.at(job.task->Id()).get();  // null on Bullet
  auto& env = ws.envs[job.task->Id()];
  if (!env) env = sim::MakeEnvironment(*job.task, scene);
  auto& fork = ws.forks[job.task->Id()];
  if (!fork) fork = sim::MakeEnvironment(*job.task, scene);
  if (!ws.policy) ws.policy = policies::MakePolicy(c.policy, pc);
  if (!ws.monitor) ws.monitor = std::make_unique<detector::Monitor>(detector::Monitor::Load(det.path));
  const uint64_t seed = EpisodeSeed(c.seed, c.suite, job.task->Name(), job.k);
  ClosedLoopEpisode& e = rec.e;
  e.id = job.id;
  e.task = job.task->Id();
  e.seed = seed;

  // the episode's video: the monitored branch, with the Monitor's score and band
  std::unique_ptr<sim::VideoWriter> video;
  sim::Image image;
  FrameSink frame;
  if (job.k < c.video_per_task) {
    auto& r = ws.renderers[job.task->Id()];
    if (!r) r = sim::MakeOsMesaRenderer(env->RenderModel(), c.video_size, c.video_size);
    e.video = "videos/ep_" + std::to_string(job.id) + ".mp4";
    video = std::make_unique<sim::VideoWriter>((fs::path(c.out) / e.video).string(), c.video_size, c.video_size,
                                               job.task->ControlHz());
    frame = [&, renderer = r.get()](const sim::Environment& at, const std::string& caption) {
      renderer->Render(at.RenderModel(), at.RenderData(), "agentview", &image);
      video->Write(image, caption);
    };
  }
  char score_text[96] = "";

  // the continued branch, the monitor watching; the sweep's bands judge the same scores
  RolloutOptions ro;
  ro.times = &ws.times;
  ro.camera_renderer = WorkerCameraRenderer(ws.cameras, *env, *ws.policy);
  // a replay of the run (the replay policy is another instance of the same one) sees its images
  // through the same renderer
  RolloutOptions replay_ro;
  replay_ro.camera_renderer = ro.camera_renderer;
  ws.monitor->Reset();
  std::vector<int> sweep_alarm(sweep_bands.size(), -1), sweep_window(sweep_bands.size(), -1);
  struct Fork {
    std::shared_ptr<const sim::EnvState> snap;
    sim::FailureTracker tracker;
  };
  std::map<int, Fork> forks;  // by the alarm step they were taken after
  EpisodeStepper stepper(*env, *ws.policy, job.id, seed, ro, job.k);
  while (!stepper.done()) {
    const policies::PolicyOutput& out = stepper.Act();
    const auto t0 = Clock::now();
    const detector::MonitorOutput mo = ws.monitor->Step(out.embedding);
    ws.monitor_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    ++ws.monitor_steps;
    const int t = stepper.step();
    stepper.Execute();
    bool fork_here = false;
    if (mo.alarm && e.alarm_step < 0) {
      e.alarm_step = t;
      e.alarm_window = mo.window_index;
      fork_here = true;
    }
    for (size_t k = 0; k < sweep_bands.size(); ++k)
      if (mo.updated && sweep_alarm[k] < 0 && sweep_bands[k].Alarm(size_t(mo.window_index), mo.score)) {
        sweep_alarm[k] = t;
        sweep_window[k] = mo.window_index;
        fork_here = true;
      }
    if (fork_here) forks.emplace(t, Fork{env->Save(), stepper.tracker()});
    // the video shows the monitored branch: the policy until the alarm, then the intervention
    if (frame && (e.alarm_step < 0 || e.alarm_step == t)) {
      if (mo.updated) std::snprintf(score_text, sizeof(score_text), " score %.3f / band %.3f", mo.score, mo.threshold);
      frame(*env, "t=" + std::to_string(t + 1) + score_text + (e.alarm_step == t ? " ALARM" : "") +
                      (stepper.success() ? " success" : ""));
    }
  }
  const core::Episode ep = stepper.Finish();
  e.success_continue = ep.success;
  e.length_continue = ep.length;
  e.onset_step = ep.onset_step;
  e.failure_type = ep.failure_type;
  // the baselines' first alarms, from their causal curves on this run; the forks they need
  // come from one replay of the episode
  const size_t nb = det.baselines.size();
  std::vector<std::vector<int>> base_alarm(nb, std::vector<int>(sweep_bands.size(), -1)), base_window = base_alarm;
  std::set<int> need;
  for (size_t m = 0; m < nb; ++m) {
    const DetectorChoice::Baseline& b = det.baselines[m];
    if (!b.skipped.empty()) continue;
    std::vector<float> curve;
    {
      const std::lock_guard<std::mutex> hold(*b.mu);
      curve = b.scorer->Score(ep);
    }
    for (size_t k = 0; k < sweep_bands.size(); ++k) {
      const int a = detector::FirstAlarm(curve, b.bands[k]);
      if (a < 0) continue;
      base_window[m][k] = a;
      base_alarm[m][k] = std::min(ep.length, (a + 1) * det.window) - 1;
      if (!forks.count(base_alarm[m][k])) need.insert(base_alarm[m][k]);
    }
  }
  if (!need.empty() && c.on_alarm != OnAlarm::kReplan) {  // replan's points replay from the start
    if (!ws.replay_policy) ws.replay_policy = policies::MakePolicy(c.policy, pc);
    EpisodeStepper replay(*fork, *ws.replay_policy, job.id, seed, replay_ro, job.k);
    while (!replay.done() && replay.step() <= *need.rbegin()) {
      const int t = replay.step();
      replay.Act();
      replay.Execute();
      if (need.count(t)) {
        forks.emplace(t, Fork{fork->Save(), replay.tracker()});
      } else if (auto it = forks.find(t); it != forks.end()) {
        CheckReplay(*fork, *it->second.snap, job.id, t);  // the online fork of this step
      }
    }
  }
  std::map<int, Branch> branches;  // stop / takeover outcomes by alarm step
  // the primary alarm's branch is the one the video shows (frame), the others run unseen
  auto branch_at = [&](int step, const FrameSink& sink = nullptr) -> const Branch& {
    auto it = branches.find(step);
    if (it == branches.end()) {
      const Fork& f = forks.at(step);
      it = branches.emplace(step, Intervene(c, ws, *fork, *job.task, *f.snap, f.tracker, step, seed, ep.length, sink)).first;
    }
    return it->second;
  };
  if (e.alarm_step < 0) {
    NoAlarm(e);
  } else if (c.on_alarm != OnAlarm::kReplan) {
    e.interventions = 1;
    Judge(e, c.on_alarm, branch_at(e.alarm_step, frame), EventsFrom(stepper.tracker(), e.alarm_step));
  } else {
    // replan: the policy's state at the alarm, rebuilt by replaying the prefix
    if (!ws.replay_policy) ws.replay_policy = policies::MakePolicy(c.policy, pc);
    if (!ws.replay_monitor) ws.replay_monitor = std::make_unique<detector::Monitor>(detector::Monitor::Load(det.path));
    ws.replay_monitor->Reset();
    EpisodeStepper replay(*fork, *ws.replay_policy, job.id, seed, replay_ro, job.k);
    while (!replay.done() && replay.step() <= e.alarm_step) {
      ws.replay_monitor->Step(replay.Act().embedding);
      replay.Execute();
    }
    CheckReplay(*fork, *forks.at(e.alarm_step).snap, job.id, e.alarm_step);
    ws.replay_policy->Replan();
    e.interventions = 1;
    while (!replay.done()) {
      const detector::MonitorOutput mo = ws.replay_monitor->Step(replay.Act().embedding);
      replay.Execute();
      const bool again = mo.alarm && e.interventions < c.max_replans && !replay.done();
      if (again) {
        ws.replay_policy->Replan();
        ++e.interventions;
      }
      if (frame)
        frame(*fork, "REPLANNED x" + std::to_string(e.interventions) + " t=" + std::to_string(replay.step()) +
                         (again ? " ALARM" : "") + (replay.success() ? " success" : ""));
    }
    Branch b;
    b.success = replay.success();
    b.length = replay.step();
    b.events = EventsFrom(replay.tracker(), e.alarm_step);
    Judge(e, c.on_alarm, b, EventsFrom(stepper.tracker(), e.alarm_step));
  }
  if (video) {
    if (e.alarm_step < 0 && !e.success_continue)
      for (int i = 0; i < 10; ++i) frame(*env, "no alarm, failure");
    video->Close();
  }
  // replan on the curve: a point's outcome depends on its method's later alarms too, so each
  // sequence of replan steps is its own run, replayed from the start with Replan() after each
  // of them (kept by sequence: the methods and alphas share their prefixes)
  struct Replanned {
    core::Episode ep;
    Branch b;
  };
  std::map<std::vector<int>, Replanned> replanned;
  auto replan_run = [&](const std::vector<int>& at) -> const Replanned& {
    if (auto it = replanned.find(at); it != replanned.end()) return it->second;
    if (!ws.replay_policy) ws.replay_policy = policies::MakePolicy(c.policy, pc);
    EpisodeStepper replay(*fork, *ws.replay_policy, job.id, seed, replay_ro, job.k);
    size_t next = 0;
    while (!replay.done()) {
      const int t = replay.step();
      replay.Act();
      replay.Execute();
      if (next < at.size() && at[next] == t) {
        ws.replay_policy->Replan();
        ++next;
      }
    }
    Replanned r;
    r.b.success = replay.success();
    r.b.length = replay.step();
    r.b.events = EventsFrom(replay.tracker(), at.front());
    r.ep = replay.Finish();
    return replanned.emplace(at, std::move(r)).first->second;
  };
  // method m's first alarm at sweep alpha k after step `after` on a run, before its last step
  // (a replan there would come too late); -1 when none. Hide-and-Seek's comes from a Monitor
  // over the run's embeddings, a baseline's from its causal curve on the run.
  auto next_alarm = [&](size_t m, size_t k, const core::Episode& run, int after) -> int {
    if (m == 0) {
      if (!ws.sweep_monitor) ws.sweep_monitor = std::make_unique<detector::Monitor>(detector::Monitor::Load(det.path));
      ws.sweep_monitor->Reset();
      for (int t = 0; t + 1 < run.length; ++t) {
        const detector::MonitorOutput mo =
            ws.sweep_monitor->Step({run.embeddings.row(t).data(), size_t(run.embeddings.cols())});
        if (t > after && mo.updated && sweep_bands[k].Alarm(size_t(mo.window_index), mo.score)) return t;
      }
      return -1;
    }
    const DetectorChoice::Baseline& b = det.baselines[m - 1];
    std::vector<float> curve;
    {
      const std::lock_guard<std::mutex> hold(*b.mu);
      curve = b.scorer->Score(run);
    }
    for (size_t w = 0; w < curve.size(); ++w) {
      const int t = std::min(run.length, int(w + 1) * det.window) - 1;
      if (t > after && t + 1 < run.length && b.bands[k].Alarm(w, curve[w])) return t;
    }
    return -1;
  };
  // x alarmed first at x.alarm_step under method m at alpha k: replans until no further alarm
  // or max_replans
  auto judge_replan = [&](ClosedLoopEpisode& x, size_t m, size_t k) {
    std::vector<int> at = {x.alarm_step};
    const Replanned* r = &replan_run(at);
    while (int(at.size()) < c.max_replans) {
      const int t = next_alarm(m, k, r->ep, at.back());
      if (t < 0) break;
      at.push_back(t);
      r = &replan_run(at);
    }
    x.interventions = int(at.size());
    Judge(x, c.on_alarm, r->b, EventsFrom(stepper.tracker(), x.alarm_step));
  };
  // the assistance curve: the same episode under each method's band at each alpha
  for (size_t m = 0; m <= nb; ++m) {
    if (m > 0 && !det.baselines[m - 1].skipped.empty()) continue;
    for (size_t k = 0; k < sweep_bands.size(); ++k) {
      ClosedLoopEpisode& x = rec.sweep[m][k];
      x = e;
      x.alarm_step = m == 0 ? sweep_alarm[k] : base_alarm[m - 1][k];
      x.alarm_window = m == 0 ? sweep_window[k] : base_window[m - 1][k];
      x.interventions = x.alarm_step >= 0;
      if (x.alarm_step < 0) {
        NoAlarm(x);
      } else if (c.on_alarm == OnAlarm::kReplan) {
        judge_replan(x, m, k);
      } else {
        Judge(x, c.on_alarm, branch_at(x.alarm_step), EventsFrom(stepper.tracker(), x.alarm_step));
      }
    }
  }
  // the oracle: the intervention exactly at the simulator's onset (from step 1 for an onset
  // at step 0), the policy's prefix replayed to it
  if (!sweep_bands.empty()) {
    ClosedLoopEpisode& o = rec.oracle.emplace();
    o = e;
    o.alarm_window = -1;
    o.interventions = 0;
    o.alarm_step = -1;
    if (!e.success_continue && e.onset_step && c.on_alarm == OnAlarm::kReplan) {
      // one replan at the onset, no monitor after it
      o.alarm_step = std::max(*e.onset_step - 1, 0);
      o.interventions = 1;
      Judge(o, c.on_alarm, replan_run({o.alarm_step}).b, EventsFrom(stepper.tracker(), o.alarm_step));
    } else if (!e.success_continue && e.onset_step) {
      const int at = std::max(*e.onset_step - 1, 0);
      if (!ws.replay_policy) ws.replay_policy = policies::MakePolicy(c.policy, pc);
      EpisodeStepper replay(*fork, *ws.replay_policy, job.id, seed, replay_ro, job.k);
      while (!replay.done() && replay.step() <= at) {
        replay.Act();
        replay.Execute();
      }
      const std::unique_ptr<sim::EnvState> snap = fork->Save();
      o.alarm_step = at;
      o.interventions = 1;
      Judge(o, c.on_alarm, Intervene(c, ws, *fork, *job.task, *snap, replay.tracker(), at, seed, ep.length),
            EventsFrom(stepper.tracker(), at));
    } else {
      NoAlarm(o);
    }
  }
  rec.monitor_seconds = ws.monitor_seconds - mon0;
  rec.monitor_steps = ws.monitor_steps - mon_steps0;
  rec.policy_seconds = ws.times.policy - pol0;
  rec.steps = ws.times.steps - steps0;
  rec.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return rec;
}

}  // namespace

std::vector<double> AssistanceAlphas() { return {0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5}; }

ClosedLoopSummary SummarizeClosedLoop(const std::vector<ClosedLoopEpisode>& episodes, OnAlarm on_alarm, int control_hz) {
  ClosedLoopSummary s;
  s.episodes = int(episodes.size());
  int succ_c = 0, succ_m = 0, interventions = 0, alarmed_succ_m = 0, alarmed_succ_c = 0;
  std::vector<double> lead;
  for (const ClosedLoopEpisode& e : episodes) {
    succ_c += e.success_continue;
    succ_m += e.success_monitored;
    interventions += e.interventions;
    s.stopped += e.stopped;
    s.harm_avoided += e.harm_avoided;
    s.irreversible_after_alarm += e.irreversible_after_alarm;
    if (e.alarm_step < 0) {
      (e.success_continue ? s.clean : s.missed) += 1;
      continue;
    }
    ++s.alarms;
    (e.success_continue ? s.unnecessary : s.necessary) += 1;
    alarmed_succ_m += e.success_monitored;
    alarmed_succ_c += e.success_continue;
    if (on_alarm != OnAlarm::kStop) {
      if (!e.success_continue && e.success_monitored) ++s.rescued;
      else if (e.success_continue && !e.success_monitored) ++s.harmful;
      else ++s.neutral;
    }
    if (!e.success_continue && e.onset_step) lead.push_back(double(*e.onset_step - e.alarm_step) / control_hz);
  }
  const double n = std::max(1, s.episodes);
  s.success_no_monitor = succ_c / n;
  s.success_with_monitor = succ_m / n;
  s.interventions_per_episode = interventions / n;
  s.unnecessary_rate = s.alarms ? double(s.unnecessary) / s.alarms : kNaN;
  s.rescue_rate = on_alarm == OnAlarm::kStop || s.necessary == 0 ? kNaN : double(s.rescued) / s.necessary;
  s.recovery_gain = s.alarms ? double(alarmed_succ_m - alarmed_succ_c) / s.alarms : kNaN;
  const MeanSd m = Summarize(lead);
  s.lead_count = m.n;
  s.lead_seconds_mean = m.n ? m.mean : kNaN;
  s.lead_seconds_sd = m.sd;
  return s;
}

namespace {
// the episode's fields, one list (STYLE.md 9): the optional onset and the failure type are
// written beside them
constexpr auto kEpisodeFields = [](auto& e, auto&& v) {
  v("id", e.id);
  v("task", e.task);
  v("seed", e.seed);
  v("success_continue", e.success_continue);
  v("length_continue", e.length_continue);
  v("alarm_step", e.alarm_step);
  v("alarm_window", e.alarm_window);
  v("success_monitored", e.success_monitored);
  v("length_monitored", e.length_monitored);
  v("stopped", e.stopped);
  v("interventions", e.interventions);
  v("expert_steps", e.expert_steps);
  v("irreversible_after_alarm", e.irreversible_after_alarm);
  v("harm_avoided", e.harm_avoided);
  v("verdict", e.verdict);
  v("video", e.video);
};
}  // namespace

json ToJson(const ClosedLoopEpisode& e) {
  json j = json::object();
  kEpisodeFields(e, [&](const char* key, const auto& value) { j[key] = value; });
  j["onset_step"] = e.onset_step ? json(*e.onset_step) : json(nullptr);
  j["failure_type"] = core::FailureTypeName(e.failure_type);
  return j;
}

ClosedLoopEpisode ClosedLoopEpisodeFromJson(const json& j) {
  ClosedLoopEpisode e;
  kEpisodeFields(e, [&](const char* key, auto& value) { j.at(key).get_to(value); });
  if (!j.at("onset_step").is_null()) e.onset_step = j.at("onset_step").get<int>();
  e.failure_type = core::ParseFailureType(j.at("failure_type").get<std::string>());
  return e;
}

namespace {

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json SummaryJson(const ClosedLoopSummary& s) {
  return {{"episodes", s.episodes},
          {"alarms", s.alarms},
          {"necessary", s.necessary},
          {"unnecessary", s.unnecessary},
          {"rescued", s.rescued},
          {"harmful", s.harmful},
          {"neutral", s.neutral},
          {"missed", s.missed},
          {"clean", s.clean},
          {"stopped", s.stopped},
          {"harm_avoided", s.harm_avoided},
          {"irreversible_after_alarm", s.irreversible_after_alarm},
          {"success_no_monitor", s.success_no_monitor},
          {"success_with_monitor", s.success_with_monitor},
          {"interventions_per_episode", s.interventions_per_episode},
          {"unnecessary_rate", NumberOrNull(s.unnecessary_rate)},
          {"rescue_rate", NumberOrNull(s.rescue_rate)},
          {"recovery_gain", NumberOrNull(s.recovery_gain)},
          {"lead_seconds_mean", NumberOrNull(s.lead_seconds_mean)},
          {"lead_seconds_sd", NumberOrNull(s.lead_seconds_sd)},
          {"lead_count", s.lead_count},
          {"monitor_us_per_step", s.monitor_us_per_step},
          {"policy_ms_per_step", s.policy_ms_per_step},
          {"seconds", s.seconds},
          {"prepare_seconds", s.prepare_seconds}};
}

std::string Stem(const ClosedLoopConfig& c) { return c.name.empty() ? c.suite : c.name; }

Table MakeTable(const ClosedLoopConfig& c, const ClosedLoopResult& r, const std::string& machine) {
  const ClosedLoopSummary& s = r.summary;
  Table t;
  t.id = "closed_loop_" + Stem(c);
  t.title = "Closed loop on " + c.suite + ": " + c.policy + " with the Hide-and-Seek monitor";
  t.caption = std::to_string(s.episodes) + " episodes (" + std::to_string(c.episodes_per_task) +
              " per task, collection seed " + std::to_string(c.seed) + "); intervention on the first alarm, from the next step; " +
              "each episode also run without the monitor acting (the counterfactual fork). Lead time: simulator onset - alarm, " +
              "over alarmed failures with an onset. Monitor latency inside the loop on " + machine + ".";
  t.columns = {{{"Policy"}}, {{"On alarm"}}, {{"alpha"}}, {{"SR without monitor"}}, {{"SR with monitor"}},
               {{"Interventions / episode"}}, {{"Unnecessary rate"}}, {{"Rescue rate"}}, {{"Recovery gain"}},
               {{"Lead time (s)"}}, {{"Harm avoided"}}, {{"Monitor (us / step)"}}, {{"Policy (ms / step)"}}};
  auto pct = [](double v) { return NumberCell(100 * v, kNaN, 1); };
  t.rows.push_back({TextCell(c.policy), TextCell(OnAlarmName(c.on_alarm)), NumberCell(r.alpha, kNaN, 2),
                    pct(s.success_no_monitor), pct(s.success_with_monitor), NumberCell(s.interventions_per_episode, kNaN, 2),
                    NumberCell(s.unnecessary_rate, kNaN, 2), NumberCell(s.rescue_rate, kNaN, 2),
                    NumberCell(s.recovery_gain, kNaN, 2), NumberCell(s.lead_seconds_mean, s.lead_seconds_sd, 2),
                    TextCell(std::to_string(s.harm_avoided) + " / " + std::to_string(s.irreversible_after_alarm)),
                    NumberCell(s.monitor_us_per_step, kNaN, 1), NumberCell(s.policy_ms_per_step, kNaN, 2)});
  t.notes.push_back("alarms " + std::to_string(s.alarms) + ": necessary " + std::to_string(s.necessary) + ", unnecessary " +
                    std::to_string(s.unnecessary) +
                    (c.on_alarm == OnAlarm::kStop ? "" : "; rescued " + std::to_string(s.rescued) + ", harmful " +
                                                             std::to_string(s.harmful) + ", neutral " + std::to_string(s.neutral)) +
                    "; no alarm: missed failures " + std::to_string(s.missed) + ", clean successes " + std::to_string(s.clean));
  t.notes.push_back("harm avoided: irreversible events (drop, collision) at or after the alarm in the run without the "
                    "monitor that the monitored run did not have / all such events");
  return t;
}

// The assistance curve as a table: one row per alpha, then the references.
Table SweepTable(const ClosedLoopConfig& c, const ClosedLoopResult& r) {
  Table t;
  t.id = "assistance_" + Stem(c);
  const bool replan = c.on_alarm == OnAlarm::kReplan;
  t.title = "Assistance curve on " + c.suite + ": " + c.policy + ", " + OnAlarmName(c.on_alarm) +
            (replan ? " on every alarm (at most " + std::to_string(c.max_replans) + ")" : " on the first alarm");
  t.caption = "The same " + std::to_string(r.summary.episodes) +
              " episodes under each method's functional band at each alpha (fitted on the training data's split-seed-0 "
              "training episodes, calibrated on every other success; baselines at " +
              std::string(c.sweep_configs.empty() ? "their default configs" : "the configs chosen on seen tasks") +
              ", their first alarms from their causal curves on the run without a monitor" +
              (replan ? "; after each replan the method watches the replanned run, and each sequence of replans is its "
                        "own run replayed from the start" : "") +
              "); no monitor and an oracle intervening at the simulator's onset" + (replan ? " (one replan there)" : "") +
              " as references.";
  t.columns = {{{"Monitor"}}, {{"alpha"}}, {{"Interventions / episode"}}, {{"Success rate"}}, {{"Unnecessary rate"}},
               {{"Rescue rate"}}, {{"Lead time (s)"}}};
  auto row = [&](const std::string& name, double alpha, const ClosedLoopSummary& s) {
    t.rows.push_back({TextCell(name), NumberCell(alpha, kNaN, 2), NumberCell(s.interventions_per_episode, kNaN, 2),
                      NumberCell(100 * s.success_with_monitor, kNaN, 1), NumberCell(s.unnecessary_rate, kNaN, 2),
                      NumberCell(s.rescue_rate, kNaN, 2), NumberCell(s.lead_seconds_mean, s.lead_seconds_sd, 2)});
  };
  ClosedLoopSummary none = r.summary;
  none.interventions_per_episode = 0;
  none.success_with_monitor = none.success_no_monitor;
  none.unnecessary_rate = none.rescue_rate = none.lead_seconds_mean = none.lead_seconds_sd = kNaN;
  row("no monitor", kNaN, none);
  for (const SweepCurve& curve : r.sweep) {
    if (!curve.skipped.empty()) {
      t.notes.push_back(curve.label + ": skipped, " + curve.skipped);
      continue;
    }
    for (const SweepPoint& p : curve.points) row(curve.label, p.alpha, p.summary);
  }
  row("oracle at onset", kNaN, *r.oracle);
  return t;
}

Figure AssistanceFigure(const ClosedLoopConfig& c, const ClosedLoopResult& r) {
  LinePlot p;
  p.title = c.policy + " on " + c.suite + ", " + OnAlarmName(c.on_alarm) +
            (c.on_alarm == OnAlarm::kReplan ? " on every alarm" : " on the first alarm") + " (alpha " +
            std::to_string(c.sweep_alphas.front()).substr(0, 4) + " to " + std::to_string(c.sweep_alphas.back()).substr(0, 4) + ")";
  p.xlabel = "interventions per episode";
  p.ylabel = "success rate (%)";
  const char* colors[] = {"#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
  size_t n = 0;
  for (const SweepCurve& curve : r.sweep) {
    if (!curve.skipped.empty()) continue;
    Series h{curve.label, {}, {}, {}, {}, "linespoints", colors[n++ % 8], false};
    // drawn in the order of interventions (alpha does not order them: the band is not
    // monotone in alpha)
    std::vector<std::pair<double, double>> xy;
    for (const SweepPoint& s : curve.points) xy.push_back({s.summary.interventions_per_episode, 100 * s.summary.success_with_monitor});
    std::stable_sort(xy.begin(), xy.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [x, y] : xy) {
      h.x.push_back(x);
      h.y.push_back(y);
    }
    p.series.push_back(h);
  }
  p.series.push_back({"no monitor", {0.0, 1.0}, {100 * r.summary.success_no_monitor, 100 * r.summary.success_no_monitor},
                      {}, {}, "lines", "#777777", true});
  p.series.push_back({"oracle at onset", {r.oracle->interventions_per_episode}, {100 * r.oracle->success_with_monitor}, {}, {},
                      "points", "#d62728", false});
  p.xrange = std::make_pair(0.0, 1.0);
  p.yrange = std::make_pair(0.0, 100.0);
  Figure f;
  f.panels.push_back(p);
  return f;
}

}  // namespace

ClosedLoopEpisodes::ClosedLoopEpisodes(const ClosedLoopConfig& config, bool lock) : s_(std::make_unique<State>()) {
  State& st = *s_;
  st.c = config;
  const ClosedLoopConfig& c = st.c;
  if (c.out.empty()) throw Error("closed-loop: --out DIR is required");
  if (c.episodes_per_task < 1) throw Error("closed-loop: --episodes-per-task must be >= 1");
  if (c.jobs < 1) throw Error("closed-loop: --jobs must be >= 1");
  if (c.takeover_steps < 1) throw Error("closed-loop: --takeover-steps must be >= 1");
  if (c.max_replans < 1) throw Error("closed-loop: --max-replans must be >= 1");
  if (c.video_per_task < 0 || c.video_size < 16 || c.video_size > 1024)
    throw Error("closed-loop: --video must be >= 0 and --video-size in [16, 1024]");
  st.all = sim::SuiteTasks(c.suite);
  st.tasks = SelectTasks(st.all, c.tasks, "closed-loop", c.suite);
  if (c.video_per_task > 0) fs::create_directories(fs::path(c.out) / "videos");
  policies::PolicyConfig& pc = st.pc;
  pc.embed_dim = policies::DefaultEmbedDim(c.policy);
  pc.weights = c.policy_file;
  if (!c.policy_file.empty() && !policies::IsLearnedPolicy(c.policy))
    throw Error("closed-loop: --policy-file is for the learned policies, not '" + c.policy + "'");
  const std::string trained_for = policies::PolicySuite(c.policy);
  if (!trained_for.empty() && trained_for != c.suite)
    throw Error("closed-loop: policy " + c.policy + " is trained for suite " + trained_for + ", not " + c.suite);
  auto probe = policies::MakePolicy(c.policy, pc);
  if (c.on_alarm == OnAlarm::kReplan && !probe->Replan())
    throw Error("closed-loop: policy " + c.policy +
                " keeps no plan across steps (it infers every step), so --on-alarm replan would change nothing");
  fs::create_directories(c.out);
  if (lock) st.lock = std::make_unique<core::DirLock>(c.out, "closed-loop folder");
  if (!c.sweep_methods.empty() && c.sweep_alphas.empty())
    throw Error("closed-loop: --sweep-methods needs --sweep (the baselines are judged on the assistance curve)");
  for (const auto& [m, config] : c.sweep_configs) {
    if (!std::count(c.sweep_methods.begin(), c.sweep_methods.end(), m))
      throw Error("closed-loop: a config for " + m + ", which is not among the sweep's methods");
    try {
      baselines::MakeScorer(m, config);
    } catch (const Error& e) {
      throw Error("closed-loop: the config of " + m + ": " + e.what());
    }
  }
  for (const std::string& m : c.sweep_methods) {
    if (m == "hide-and-seek") throw Error("closed-loop: --sweep-methods: Hide-and-Seek is on the curve already");
    baselines::FindMethod(m);  // unknown names: fdb::Error listing the known ones
  }
  if (!c.sweep_alphas.empty() && c.train_data.empty())
    throw Error("closed-loop: the alpha sweep calibrates a band per alpha: give --train-data DIR");
  st.det = PrepareDetector(c, probe->EmbedDim());
  for (const sim::Task* t : st.tasks) st.scenes[t->Id()] = sim::MakeScene(*t);
  for (const sim::Task* t : st.tasks)
    for (int k = 0; k < c.episodes_per_task; ++k) st.jobs.push_back({t, k, t->Id() * c.episodes_per_task + k});
  for (double a : c.sweep_alphas) {
    if (!(a > 0 && a < 1)) throw Error("closed-loop: sweep alpha " + std::to_string(a) + " is not in (0, 1)");
    st.sweep_bands.push_back(SweepBand(st.det.calib, st.det.band_seed, a));
  }
  // the records' key: everything an episode's outcome depends on, by content, not by where
  // the files are (a run folder moved or run elsewhere, as under mpirun, keeps its records):
  // the detector's bytes, and for --train-data the calibration curves fitted from it
  json key = ConfigJson(c, st.det);
  key.erase("detector");
  key.erase("train_data");
  key["train_data_given"] = !c.train_data.empty();
  std::string curves;
  auto add = [&](const std::vector<std::vector<float>>& calib) {
    curves += std::to_string(calib.size()) + ";";
    for (const auto& curve : calib)
      curves += std::to_string(curve.size()) + ":" +
                std::string(reinterpret_cast<const char*>(curve.data()), curve.size() * sizeof(float));
  };
  add(st.det.calib);
  for (const auto& b : st.det.baselines) add(b.calib);
  key["calibration_fnv1a"] = core::Fnv1a64(curves.data(), curves.size());
  key["tasks"] = c.tasks;
  key["video_per_task"] = c.video_per_task;
  key["video_size"] = c.video_size;
  key["name"] = c.name;
  const std::string bytes = core::ReadFile(st.det.path);
  key["detector_fnv1a"] = core::Fnv1a64(bytes.data(), bytes.size());
  if (const auto* lp = dynamic_cast<const policies::learned::LearnedPolicy*>(probe.get()))
    key["policy_weights_hash"] = lp->WeightsHash();  // weights retrained into the same file
  key["record_version"] = 2;
  st.key = core::HashHex(key.dump());
}


ClosedLoopEpisodes::~ClosedLoopEpisodes() = default;

std::vector<int> ClosedLoopEpisodes::Ids() const {
  std::vector<int> ids;
  for (const State::Job& j : s_->jobs) ids.push_back(j.id);
  return ids;
}

std::vector<int> ClosedLoopEpisodes::Missing() const {
  std::vector<int> ids;
  for (size_t i = 0; i < s_->jobs.size(); ++i)
    if (!LoadRecord(*s_, i)) ids.push_back(s_->jobs[i].id);
  return ids;
}

void ClosedLoopEpisodes::Hold(int jobs, bool quiet) {
  if (jobs < 1) throw Error("closed-loop: --jobs must be >= 1");
  s_->c.jobs = jobs;
  s_->c.quiet = quiet;
  if (!s_->lock) s_->lock = std::make_unique<core::DirLock>(s_->c.out, "closed-loop folder");
}

void ClosedLoopEpisodes::Run(const std::vector<int>& ids) const {
  std::vector<size_t> which;
  for (int id : ids) {
    size_t i = 0;
    while (i < s_->jobs.size() && s_->jobs[i].id != id) ++i;
    if (i == s_->jobs.size()) throw Error("closed-loop: no episode " + std::to_string(id) + " in this run");
    which.push_back(i);
  }
  Records(*s_, which);
}

namespace {
// rank 0's run prepared by RunClosedLoopOverRanks for this config, taken out of the rank's cache
// (null when there is none)
std::unique_ptr<ClosedLoopEpisodes> TakePrepared(const ClosedLoopConfig& config);
}  // namespace

ClosedLoopResult RunClosedLoop(const ClosedLoopConfig& config) {
  const auto start = Clock::now();
  // the run RunClosedLoopOverRanks prepared on this rank, or a new one (the checks either way)
  std::unique_ptr<ClosedLoopEpisodes> runner = TakePrepared(config);
  if (runner) {
    runner->Hold(config.jobs, config.quiet);
  } else {
    runner = std::make_unique<ClosedLoopEpisodes>(config, true);
  }
  const double prepare_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const ClosedLoopEpisodes::State& st = runner->state();
  const ClosedLoopConfig& c = st.c;
  const DetectorChoice& det = st.det;
  const auto& tasks = st.tasks;
  const std::vector<detector::Band>& sweep_bands = st.sweep_bands;
  std::vector<size_t> every(st.jobs.size());
  for (size_t i = 0; i < every.size(); ++i) every[i] = i;
  const std::vector<EpisodeRecord> records = Records(st, every);

  ClosedLoopResult result;
  result.alpha = det.alpha;
  result.detector = det.path;
  // [method: Hide-and-Seek, then the baselines][alpha][episode]
  std::vector<std::vector<std::vector<ClosedLoopEpisode>>> sweep_eps(
      1 + det.baselines.size(), std::vector<std::vector<ClosedLoopEpisode>>(sweep_bands.size()));
  std::vector<ClosedLoopEpisode> oracle_eps;
  double mon = 0, pol = 0;
  int64_t mon_steps = 0, steps = 0;
  for (const EpisodeRecord& r : records) {
    result.episodes.push_back(r.e);
    for (size_t m = 0; m < sweep_eps.size(); ++m)
      for (size_t k = 0; k < sweep_bands.size(); ++k) sweep_eps[m][k].push_back(r.sweep.at(m).at(k));
    if (!sweep_bands.empty()) oracle_eps.push_back(r.oracle.value());
    mon += r.monitor_seconds;
    mon_steps += r.monitor_steps;
    pol += r.policy_seconds;
    steps += r.steps;
  }
  const int hz = tasks.front()->ControlHz();
  result.summary = SummarizeClosedLoop(result.episodes, c.on_alarm, hz);
  result.summary.monitor_us_per_step = mon_steps ? 1e6 * mon / double(mon_steps) : kNaN;
  result.summary.policy_ms_per_step = steps ? 1e3 * pol / double(steps) : kNaN;
  result.summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result.summary.prepare_seconds = prepare_seconds;

  json prov = MakeProvenance("closed-loop", c.seed);
  result.table = MakeTable(c, result, CpuModel());
  if (!sweep_bands.empty()) {
    for (size_t m = 0; m < sweep_eps.size(); ++m) {
      SweepCurve curve;
      curve.method = m == 0 ? "hide-and-seek" : det.baselines[m - 1].name;
      curve.label = MethodDisplayName(curve.method);
      if (m > 0) curve.skipped = det.baselines[m - 1].skipped;
      if (curve.skipped.empty())
        for (size_t k = 0; k < sweep_bands.size(); ++k)
          curve.points.push_back({c.sweep_alphas[k], SummarizeClosedLoop(sweep_eps[m][k], c.on_alarm, hz)});
      result.sweep.push_back(std::move(curve));
    }
    result.oracle = SummarizeClosedLoop(oracle_eps, c.on_alarm, hz);
    result.sweep_table = SweepTable(c, result);
    if (GnuplotAvailable()) {
      result.figure = (fs::path(c.out) / "figures" / ("assistance_" + Stem(c) + ".png")).string();
      fs::create_directories(fs::path(result.figure).parent_path());
      WriteFigure(AssistanceFigure(c, result), result.figure);
    }
  }
  json j = {{"format", "fdbench-closed-loop"},
            {"version", 1},
            {"config", ConfigJson(c, det)},
            {"summary", SummaryJson(result.summary)},
            {"provenance", prov},
            {"episodes", json::array()}};
  for (const ClosedLoopEpisode& e : result.episodes) j["episodes"].push_back(ToJson(e));
  if (result.oracle) {
    j["sweep"] = json::array();
    for (const SweepCurve& curve : result.sweep) {
      json points = json::array();
      for (const SweepPoint& p : curve.points) points.push_back({{"alpha", p.alpha}, {"summary", SummaryJson(p.summary)}});
      j["sweep"].push_back({{"method", curve.method}, {"label", curve.label}, {"skipped", curve.skipped}, {"points", points}});
    }
    j["oracle_at_onset"] = SummaryJson(*result.oracle);
    WriteTable(*result.sweep_table, (fs::path(c.out) / "tables").string());
  }
  WriteTable(result.table, (fs::path(c.out) / "tables").string());
  core::WriteFileAtomic((fs::path(c.out) / "closed_loop.json").string(), j.dump(1) + "\n");
  return result;
}

namespace {
// one list of the fields a spec carries (STYLE.md 9); alpha, an optional, travels beside them
constexpr auto kClosedLoopFields = [](auto& c, auto&& v) {
  v("suite", c.suite);
  v("tasks", c.tasks);
  v("policy", c.policy);
  v("policy_file", c.policy_file);
  v("episodes_per_task", c.episodes_per_task);
  v("seed", c.seed);
  v("detector", c.detector);
  v("train_data", c.train_data);
  v("train_epochs", c.train_epochs);
  v("seen_tasks", c.seen_tasks);
  v("unseen_tasks", c.unseen_tasks);
  v("on_alarm", c.on_alarm);
  v("sweep_alphas", c.sweep_alphas);
  v("sweep_methods", c.sweep_methods);
  v("sweep_configs", c.sweep_configs);
  v("takeover_steps", c.takeover_steps);
  v("max_replans", c.max_replans);
  v("video_per_task", c.video_per_task);
  v("video_size", c.video_size);
  v("out", c.out);
  v("name", c.name);
};

// this rank's prepared runs (their detectors and fitted baselines), by spec, kept for the next
// items of the same runs; rank 0's is taken over by RunClosedLoop afterwards
std::map<std::string, std::unique_ptr<ClosedLoopEpisodes>>& Prepared() {
  static std::map<std::string, std::unique_ptr<ClosedLoopEpisodes>> kept;
  return kept;
}

const ClosedLoopEpisodes& PreparedFor(const ClosedLoopConfig& c, const std::string& key) {
  std::unique_ptr<ClosedLoopEpisodes>& kept = Prepared()[key];
  if (!kept) {
    try {
      kept = std::make_unique<ClosedLoopEpisodes>(c, false);
    } catch (...) {
      Prepared().erase(key);
      throw;
    }
  }
  return *kept;
}

std::unique_ptr<ClosedLoopEpisodes> TakePrepared(const ClosedLoopConfig& config) {
  auto& kept = Prepared();
  const auto it = kept.find(ClosedLoopSpec(config).dump());
  if (it == kept.end()) return nullptr;
  std::unique_ptr<ClosedLoopEpisodes> r = std::move(it->second);
  kept.erase(it);
  return r;
}
}  // namespace

json ClosedLoopSpec(const ClosedLoopConfig& c) {
  json j = ToSpec(c, kClosedLoopFields);
  j["alpha"] = c.alpha ? json(*c.alpha) : json(nullptr);
  return j;
}

ClosedLoopConfig ClosedLoopConfigFromSpec(const json& spec) {
  ClosedLoopConfig c;
  FromSpec(spec, c, kClosedLoopFields);
  if (!spec.at("alpha").is_null()) c.alpha = spec.at("alpha").get<double>();
  return c;
}

void RunClosedLoopEpisodesItem(const json& spec, int jobs) {
  ClosedLoopConfig c = ClosedLoopConfigFromSpec(spec.at("config"));
  c.jobs = jobs;
  c.quiet = true;
  PreparedFor(c, spec.at("config").dump()).Run(spec.at("ids").get<std::vector<int>>());
}

void RunClosedLoopOverRanks(const std::vector<ClosedLoopConfig>& configs) {
  if (!cluster::Active()) return;
  std::vector<cluster::Item> items;
  for (const ClosedLoopConfig& config : configs) {
    const json spec = ClosedLoopSpec(config);
    ClosedLoopConfig c = config;
    c.quiet = true;
    const std::string what = config.name.empty() ? config.suite + "/" + config.policy : config.name;
    std::vector<int> missing;
    try {
      missing = PreparedFor(c, spec.dump()).Missing();
    } catch (const std::exception& e) {
      // RunClosedLoop on rank 0 meets the same error and reports it; the other runs go on
      if (!config.quiet) std::fprintf(stderr, "cluster: the closed loop %s stays on rank 0: %s\n", what.c_str(), e.what());
      continue;
    }
    for (int id : missing)
      items.push_back({"closed-loop-episodes", {{"config", spec}, {"ids", {id}}},
                       "closed loop " + what + " episode " + std::to_string(id), 1.0});
    if (!config.quiet && !missing.empty())
      std::fprintf(stderr, "cluster: %zu closed-loop episodes of %s over %d ranks\n", missing.size(), config.out.c_str(),
                   cluster::Size());
  }
  // one batch: no rank idles at the end of one run while another run's episodes wait
  const int jobs = configs.empty() ? 1 : configs.front().jobs;
  cluster::RunItems(items, [&](const cluster::Item& it) { RunClosedLoopEpisodesItem(it.spec, jobs); });
}

void RunClosedLoopOverRanks(const ClosedLoopConfig& config) { RunClosedLoopOverRanks(std::vector{config}); }

}  // namespace fdb::bench
