#include "bench/closed_loop.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "bench/collect.h"
#include "bench/experiment.h"
#include "bench/paper.h"
#include "bench/provenance.h"
#include "bench/rollout.h"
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
#include "policies/registry.h"
#include "policies/replay/replay.h"
#include "sim/env.h"
#include "sim/failure.h"
#include "sim/registry.h"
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

// The episode's task with only the subgoals from `first` on: what the operator still has to do.
class RemainingPlan final : public sim::Task {
 public:
  RemainingPlan(const sim::Task& task, int first) : task_(task) {
    const auto plan = task.Plan();
    plan_.assign(plan.begin() + std::min<size_t>(size_t(first), plan.size()), plan.end());
  }
  std::string Suite() const override { return task_.Suite(); }
  int Id() const override { return task_.Id(); }
  std::string Name() const override { return task_.Name(); }
  std::string Instruction() const override { return task_.Instruction(); }
  std::string SceneFile() const override { return task_.SceneFile(); }
  int MaxSteps() const override { return task_.MaxSteps(); }
  int ControlHz() const override { return task_.ControlHz(); }
  std::vector<std::string> Objects() const override { return task_.Objects(); }
  std::vector<sim::Placement> Placements() const override { return task_.Placements(); }
  bool Success(const sim::SceneQuery& q) const override { return task_.Success(q); }
  std::vector<sim::Subgoal> Plan() const override { return plan_; }
  std::vector<std::string> ObservedSites() const override { return task_.ObservedSites(); }
  std::vector<std::string> ObservedJoints() const override { return task_.ObservedJoints(); }

 private:
  const sim::Task& task_;
  std::vector<sim::Subgoal> plan_;
};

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
};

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
      return out;
    }
    if (c.train_data.empty())
      throw Error(c.detector + ": the file has no band; give --train-data DIR to calibrate one on its calibration successes");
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
  const Split split = EvalSplits(rd.dataset, eps, 1).front();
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
    std::vector<const core::Episode*> train;
    for (int i : split.train) train.push_back(eps[size_t(i)]);
    detector::FitOptions fo;
    fo.window = hc.window;
    fo.seed = core::StreamKey(split.seed, "fit/hide-and-seek");
    fo.threads = c.jobs;
    fo.quiet = c.quiet;
    fitted->Fit(train, fo);
    h = fitted.get();
  }
  std::vector<std::vector<float>> calib;
  for (int i : split.calib)
    if (eps[size_t(i)]->success) calib.push_back(h->Score(*eps[size_t(i)]));
  if (calib.empty()) throw Error(where + ": no calibration successes in split seed 0 to calibrate the band on");
  detector::BandOptions bo;
  bo.seed = core::StreamKey(split.seed, "band/seen");
  bo.small = detector::SmallCalibration::kLargest;
  const detector::Band band = detector::FitFunctionalBand(calib, out.alpha, bo);
  out.path = (fs::path(c.out) / "detector.hns").string();
  h->Save(out.path, band);
  out.input_dim = h->input_dim();
  return out;
}

struct Worker {
  std::map<int, std::unique_ptr<sim::Env>> envs, forks;  // per task
  std::unique_ptr<policies::Policy> policy, replay_policy, expert;
  std::unique_ptr<detector::Monitor> monitor, replay_monitor;
  double monitor_seconds = 0;
  int64_t monitor_steps = 0;
  RolloutTimes times;
};

using Clock = std::chrono::steady_clock;

}  // namespace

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

json ToJson(const ClosedLoopEpisode& e) {
  return {{"id", e.id},
          {"task", e.task},
          {"seed", e.seed},
          {"success_continue", e.success_continue},
          {"length_continue", e.length_continue},
          {"onset_step", e.onset_step ? json(*e.onset_step) : json(nullptr)},
          {"failure_type", core::FailureTypeName(e.failure_type)},
          {"alarm_step", e.alarm_step},
          {"alarm_window", e.alarm_window},
          {"success_monitored", e.success_monitored},
          {"length_monitored", e.length_monitored},
          {"stopped", e.stopped},
          {"interventions", e.interventions},
          {"expert_steps", e.expert_steps},
          {"irreversible_after_alarm", e.irreversible_after_alarm},
          {"harm_avoided", e.harm_avoided},
          {"verdict", e.verdict}};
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
          {"seconds", s.seconds}};
}

Table MakeTable(const ClosedLoopConfig& c, const ClosedLoopResult& r, const std::string& machine) {
  const ClosedLoopSummary& s = r.summary;
  Table t;
  t.id = "closed_loop_" + c.suite;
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

}  // namespace

ClosedLoopResult RunClosedLoop(const ClosedLoopConfig& c) {
  const auto start = Clock::now();
  if (c.out.empty()) throw Error("closed-loop: --out DIR is required");
  if (c.episodes_per_task < 1) throw Error("closed-loop: --episodes-per-task must be >= 1");
  if (c.jobs < 1) throw Error("closed-loop: --jobs must be >= 1");
  if (c.takeover_steps < 1) throw Error("closed-loop: --takeover-steps must be >= 1");
  if (c.max_replans < 1) throw Error("closed-loop: --max-replans must be >= 1");
  std::vector<std::unique_ptr<sim::Task>> all = sim::SuiteTasks(c.suite);
  const std::vector<const sim::Task*> tasks = SelectTasks(all, c.tasks, "closed-loop", c.suite);
  policies::PolicyConfig pc;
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
  const core::DirLock lock(c.out, "closed-loop folder");
  const DetectorChoice det = PrepareDetector(c, probe->EmbedDim());

  std::map<int, std::unique_ptr<sim::Scene>> scenes;
  for (const sim::Task* t : tasks) scenes[t->Id()] = std::make_unique<sim::Scene>(*t);
  struct Job {
    const sim::Task* task;
    int k, id;
  };
  std::vector<Job> jobs;
  for (const sim::Task* t : tasks)
    for (int k = 0; k < c.episodes_per_task; ++k) jobs.push_back({t, k, t->Id() * c.episodes_per_task + k});

  ClosedLoopResult result;
  result.alpha = det.alpha;
  result.detector = det.path;
  result.episodes.resize(jobs.size());
  core::ThreadPool pool(std::min<int>(c.jobs, int(jobs.size())));
  std::vector<Worker> workers(pool.size());
  const nn::ScopedThreads one_thread(1);
  core::ProgressBar bar("closed-loop " + c.policy + " " + OnAlarmName(c.on_alarm), jobs.size(), c.quiet);
  pool.ParallelFor(jobs.size(), [&](size_t i, int w) {
    const Job& job = jobs[i];
    Worker& ws = workers[w];
    const sim::Scene& scene = *scenes.at(job.task->Id());
    auto& env = ws.envs[job.task->Id()];
    if (!env) env = std::make_unique<sim::Env>(scene);
    auto& fork = ws.forks[job.task->Id()];
    if (!fork) fork = std::make_unique<sim::Env>(scene);
    if (!ws.policy) ws.policy = policies::MakePolicy(c.policy, pc);
    if (!ws.monitor) ws.monitor = std::make_unique<detector::Monitor>(detector::Monitor::Load(det.path));
    const uint64_t seed = EpisodeSeed(c.seed, c.suite, job.task->Name(), job.k);
    ClosedLoopEpisode& e = result.episodes[i];
    e.id = job.id;
    e.task = job.task->Id();
    e.seed = seed;

    // the continued branch, the monitor watching
    RolloutOptions ro;
    ro.times = &ws.times;
    ws.monitor->Reset();
    std::optional<sim::EnvSnapshot> snap;
    std::optional<sim::FailureTracker> tracker_at_alarm;
    core::Episode ep;
    {
      EpisodeStepper stepper(*env, *ws.policy, job.id, seed, ro, job.k);
      while (!stepper.done()) {
        const policies::PolicyOutput& out = stepper.Act();
        const auto t0 = Clock::now();
        const detector::MonitorOutput mo = ws.monitor->Step(out.embedding);
        ws.monitor_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        ++ws.monitor_steps;
        const int t = stepper.step();
        stepper.Execute();
        if (mo.alarm && e.alarm_step < 0) {
          e.alarm_step = t;
          e.alarm_window = mo.window_index;
          snap = env->Snapshot();
          tracker_at_alarm.emplace(stepper.tracker());
        }
      }
      ep = stepper.Finish();
      e.success_continue = ep.success;
      e.length_continue = ep.length;
      e.onset_step = ep.onset_step;
      e.failure_type = ep.failure_type;
      if (e.alarm_step >= 0) {
        const auto after = EventsFrom(stepper.tracker(), e.alarm_step);
        e.irreversible_after_alarm = int(after.size());
        std::set<std::pair<int, std::string>> monitored;
        // the intervened branch, from the copy taken after the alarmed step
        if (c.on_alarm == OnAlarm::kStop) {
          fork->Restore(*snap);
          e.success_monitored = fork->Success();
          e.length_monitored = e.alarm_step + 1;
          e.stopped = true;
          e.interventions = 1;
        } else if (c.on_alarm == OnAlarm::kTakeover) {
          fork->Restore(*snap);
          sim::FailureTracker tracker = *tracker_at_alarm;
          const sim::VariantTask episode_task(*job.task, fork->variant());
          const RemainingPlan remaining(episode_task, tracker.AchievedPrefix(episode_task.Plan()));
          if (!ws.expert) ws.expert = policies::MakePolicy("scripted", {});
          ws.expert->Reset(remaining, seed);
          e.interventions = 1;
          bool success = fork->Success();
          int s = 0;
          for (; s < c.takeover_steps && !success; ++s) {
            const policies::PolicyOutput out = ws.expert->Act(fork->Observe());
            fork->Step(out.action);
            tracker.Update(fork->data(), e.alarm_step + 1 + s);
            success = fork->Success();
          }
          e.expert_steps = s;
          e.success_monitored = success;
          e.length_monitored = e.alarm_step + 1 + s;
          monitored = EventsFrom(tracker, e.alarm_step);
        } else {
          // replan: the policy's state at the alarm, rebuilt by replaying the prefix
          if (!ws.replay_policy) ws.replay_policy = policies::MakePolicy(c.policy, pc);
          if (!ws.replay_monitor) ws.replay_monitor = std::make_unique<detector::Monitor>(detector::Monitor::Load(det.path));
          ws.replay_monitor->Reset();
          EpisodeStepper replay(*fork, *ws.replay_policy, job.id, seed, {}, job.k);
          while (!replay.done() && replay.step() <= e.alarm_step) {
            ws.replay_monitor->Step(replay.Act().embedding);
            replay.Execute();
          }
          const std::string diff = sim::StateDifference(fork->model(), fork->data(), snap->data.get());
          if (!diff.empty())
            throw Error("closed-loop: episode " + std::to_string(job.id) + ": the replayed prefix differs from the snapshot at step " +
                        std::to_string(e.alarm_step) + " in " + diff + " (the policy is not deterministic in its seed)");
          ws.replay_policy->Replan();
          e.interventions = 1;
          while (!replay.done()) {
            const detector::MonitorOutput mo = ws.replay_monitor->Step(replay.Act().embedding);
            replay.Execute();
            if (mo.alarm && e.interventions < c.max_replans && !replay.done()) {
              ws.replay_policy->Replan();
              ++e.interventions;
            }
          }
          e.success_monitored = replay.success();
          e.length_monitored = replay.step();
          monitored = EventsFrom(replay.tracker(), e.alarm_step);
        }
        for (const auto& ev : after) e.harm_avoided += monitored.count(ev) == 0;
        if (c.on_alarm == OnAlarm::kStop) {
          e.verdict = e.success_continue ? "unnecessary" : "necessary";
        } else {
          e.verdict = !e.success_continue && e.success_monitored   ? "rescued"
                      : e.success_continue && !e.success_monitored ? "harmful"
                                                                   : "neutral";
        }
      } else {
        e.success_monitored = e.success_continue;
        e.length_monitored = e.length_continue;
        e.verdict = e.success_continue ? "clean" : "missed";
      }
    }
    bar.Tick();
  });

  const int hz = tasks.front()->ControlHz();
  result.summary = SummarizeClosedLoop(result.episodes, c.on_alarm, hz);
  double mon = 0, pol = 0;
  int64_t mon_steps = 0, steps = 0;
  for (const Worker& w : workers) {
    mon += w.monitor_seconds;
    mon_steps += w.monitor_steps;
    pol += w.times.policy;
    steps += w.times.steps;
  }
  result.summary.monitor_us_per_step = mon_steps ? 1e6 * mon / double(mon_steps) : kNaN;
  result.summary.policy_ms_per_step = steps ? 1e3 * pol / double(steps) : kNaN;
  result.summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();

  json prov = MakeProvenance("closed-loop", c.seed);
  result.table = MakeTable(c, result, CpuModel());
  json j = {{"format", "fdbench-closed-loop"},
            {"version", 1},
            {"config",
             {{"suite", c.suite},
              {"policy", c.policy},
              {"policy_file", c.policy_file},
              {"episodes_per_task", c.episodes_per_task},
              {"seed", c.seed},
              {"detector", det.path},
              {"train_data", c.train_data},
              {"alpha", det.alpha},
              {"on_alarm", OnAlarmName(c.on_alarm)},
              {"takeover_steps", c.takeover_steps},
              {"max_replans", c.max_replans}}},
            {"summary", SummaryJson(result.summary)},
            {"provenance", prov},
            {"episodes", json::array()}};
  for (const ClosedLoopEpisode& e : result.episodes) j["episodes"].push_back(ToJson(e));
  WriteTable(result.table, (fs::path(c.out) / "tables").string());
  core::WriteFileAtomic((fs::path(c.out) / "closed_loop.json").string(), j.dump(1) + "\n");
  return result;
}

}  // namespace fdb::bench
