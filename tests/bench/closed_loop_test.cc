#include "bench/closed_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "bench/collect.h"
#include "bench/plot.h"
#include "bench/rollout.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "detector/conformal.h"
#include "detector/hide_and_seek.h"
#include "detector/metrics.h"
#include "detector/synthetic.h"
#include "policies/registry.h"
#include "sim/env.h"
#include "sim/registry.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Dir {
  explicit Dir(const std::string& name) : path(fs::temp_directory_path() / ("fdb_cl_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
  std::string operator/(const std::string& s) const { return (path / s).string(); }
  fs::path path;
};

// A small Hide-and-Seek for d-dimensional embeddings, saved with a fixed threshold: -1 alarms at
// the first window of every episode, 2 never alarms (scores are probabilities).
std::string Detector(const Dir& dir, int d, float threshold, const std::string& name) {
  detector::SyntheticOptions so;
  so.episodes = 8;
  so.dim = d;
  so.min_steps = 12, so.max_steps = 16;
  const auto eps = detector::MakeSyntheticEpisodes(so);
  std::vector<const core::Episode*> train;
  for (const auto& e : eps) train.push_back(&e);
  detector::HnsConfig c;
  c.hidden = 8;
  c.epochs = 1;
  c.warmup_epochs = 1;
  c.batch_size = 4;
  detector::HideAndSeek h(c);
  detector::FitOptions fo;
  fo.window = 4;
  h.Fit(train, fo);
  const std::string path = dir / name;
  h.Save(path, detector::FixedBand(threshold));
  return path;
}

ClosedLoopConfig Config(const std::string& policy, const std::string& detector_file, OnAlarm a, const std::string& out) {
  ClosedLoopConfig c;
  c.suite = "libero10";
  c.tasks = {0, 4};
  c.policy = policy;
  c.episodes_per_task = 1;
  c.detector = detector_file;
  c.on_alarm = a;
  c.jobs = 2;
  c.out = out;
  c.quiet = true;
  return c;
}

void ExpectCountsAddUp(const ClosedLoopResult& r, OnAlarm a) {
  const ClosedLoopSummary& s = r.summary;
  EXPECT_EQ(s.necessary + s.unnecessary + s.missed + s.clean, s.episodes);
  EXPECT_EQ(s.necessary + s.unnecessary, s.alarms);
  if (a != OnAlarm::kStop) {
    EXPECT_EQ(s.rescued + s.harmful + s.neutral, s.alarms);
  }
  EXPECT_EQ(int(r.episodes.size()), s.episodes);
}

// runs the stepper to its end and checks that it recorded the uninterrupted episode's arrays
void ContinuesAs(EpisodeStepper& a, const core::Episode& plain) {
  while (!a.done()) {
    a.Act();
    a.Execute();
  }
  const core::Episode forked = a.Finish();
  ASSERT_EQ(forked.length, plain.length);
  EXPECT_EQ(forked.success, plain.success);
  EXPECT_TRUE(forked.embeddings == plain.embeddings);
  EXPECT_TRUE(forked.actions == plain.actions);
  EXPECT_TRUE(*forked.proprio == *plain.proprio);
  EXPECT_EQ(forked.onset_step, plain.onset_step);
}

// Restore(Snapshot()) is complete: perturbing the state and restoring it gives the same bits as
// never touching it; and a fresh stepper replaying the prefix from the seed reaches the
// snapshot byte for byte (the replay that rebuilds a policy's state for `replan`).
TEST(ClosedLoop, ForkedStateContinuesByteIdentically) {
  auto tasks = sim::SuiteTasks("libero10");
  const sim::Scene scene(*tasks[0]);
  const uint64_t seed = EpisodeSeed(0, "libero10", tasks[0]->Name(), 0);
  sim::Env env(scene), other(scene);
  auto policy = policies::MakePolicy("pi0", {});
  const core::Episode plain = RunEpisode(env, *policy, 0, seed, {}, 0);
  ASSERT_GT(plain.length, 60);

  EpisodeStepper a(env, *policy, 0, seed, {}, 0);
  for (int t = 0; t < 50; ++t) {
    a.Act();
    a.Execute();
  }
  const sim::EnvSnapshot snap = env.Snapshot();
  for (int k = 0; k < 3; ++k) env.Step({1, -1, 1, 0.5, 0, 0, 1});  // knock the state about
  EXPECT_NE(sim::StateDifference(env.model(), env.data(), snap.data.get()), "");
  env.Restore(snap);
  EXPECT_EQ(sim::StateDifference(env.model(), env.data(), snap.data.get()), "");
  ContinuesAs(a, plain);

  auto fresh = policies::MakePolicy("pi0", {});
  EpisodeStepper b(other, *fresh, 0, seed, {}, 0);
  for (int t = 0; t < 50; ++t) {
    b.Act();
    b.Execute();
  }
  EXPECT_EQ(sim::StateDifference(other.model(), other.data(), snap.data.get()), "");
}

// The same on the xArm (issue 17's seam): Bullet's fork replays the episode's actions into a
// fresh world, which continues as the uninterrupted episode does; the closed loop runs a CUBE
// task with takeover and video.
TEST(ClosedLoop, OnTheXArmTheForkReplaysExactlyAndTakeoverRuns) {
  auto tasks = sim::SuiteTasks("cube");
  const uint64_t seed = EpisodeSeed(0, "cube", tasks[2]->Name(), 0);  // two cubes: a long episode
  auto env = sim::MakeEnvironment(*tasks[2], nullptr), other = sim::MakeEnvironment(*tasks[2], nullptr);
  auto policy = policies::MakePolicy("pi0", {});
  const core::Episode plain = RunEpisode(*env, *policy, 0, seed, {}, 0);
  ASSERT_GT(plain.length, 40);
  EpisodeStepper a(*env, *policy, 0, seed, {}, 0);
  for (int t = 0; t < 30; ++t) {
    a.Act();
    a.Execute();
  }
  const std::unique_ptr<sim::EnvState> snap = env->Save();
  for (int k = 0; k < 3; ++k) env->Step({1, -1, 1, 0.5, 0, 0, 1});
  EXPECT_NE(env->Difference(*snap), "");
  env->Load(*snap);
  EXPECT_EQ(env->Difference(*snap), "");
  other->Load(*snap);  // another environment of the task reaches it too
  EXPECT_EQ(other->Difference(*snap), "");
  ContinuesAs(a, plain);

  Dir dir("xarm");
  ClosedLoopConfig c = Config("scripted", Detector(dir, 64, -1.f, "always.hns"), OnAlarm::kTakeover, dir / "cube");
  c.suite = "cube";
  c.tasks = {0};
  c.video_per_task = 1;
  c.video_size = 32;
  const ClosedLoopResult t = RunClosedLoop(c);
  ASSERT_EQ(t.episodes.size(), 1u);
  const ClosedLoopEpisode& e = t.episodes[0];
  EXPECT_EQ(e.alarm_step, 3);
  EXPECT_TRUE(e.success_continue);
  EXPECT_TRUE(e.success_monitored);  // the expert taking over from itself
  EXPECT_EQ(e.verdict, "neutral");
  EXPECT_GT(e.expert_steps, 0);
  EXPECT_GT(fs::file_size(dir / ("cube/" + e.video)), 0u);
  ExpectCountsAddUp(t, OnAlarm::kTakeover);
}

TEST(ClosedLoop, AlwaysAndNeverAlarmingDetectorsGiveTheKnownExtremes) {
  Dir dir("extremes");
  const std::string always = Detector(dir, 64, -1.f, "always.hns"), never = Detector(dir, 64, 2.f, "never.hns");

  // never: the monitored run is the run without a monitor
  const ClosedLoopResult n = RunClosedLoop(Config("scripted", never, OnAlarm::kStop, dir / "never"));
  EXPECT_EQ(n.summary.alarms, 0);
  EXPECT_EQ(n.summary.success_with_monitor, n.summary.success_no_monitor);
  EXPECT_EQ(n.summary.interventions_per_episode, 0);
  ExpectCountsAddUp(n, OnAlarm::kStop);

  // always + stop: every episode is stopped after its first window (4 steps), a failure
  ClosedLoopConfig sc = Config("scripted", always, OnAlarm::kStop, dir / "stop");
  sc.video_per_task = 1;
  sc.video_size = 64;
  const ClosedLoopResult s = RunClosedLoop(sc);
  ASSERT_EQ(s.episodes.size(), 2u);
  for (const ClosedLoopEpisode& e : s.episodes) {
    ASSERT_EQ(e.video, "videos/ep_" + std::to_string(e.id) + ".mp4");
    EXPECT_GT(fs::file_size(dir / ("stop/" + e.video)), 0u);  // 4 steps, then 20 frames held
  }
  for (const ClosedLoopEpisode& e : s.episodes) {
    EXPECT_EQ(e.alarm_step, 3);
    EXPECT_EQ(e.alarm_window, 0);
    EXPECT_EQ(e.length_monitored, 4);
    EXPECT_TRUE(e.stopped);
    EXPECT_FALSE(e.success_monitored);
    EXPECT_EQ(e.interventions, 1);
    EXPECT_EQ(e.verdict, e.success_continue ? "unnecessary" : "necessary");
  }
  EXPECT_EQ(s.summary.success_with_monitor, 0);
  EXPECT_EQ(s.summary.interventions_per_episode, 1);
  EXPECT_EQ(s.summary.success_no_monitor, n.summary.success_no_monitor);  // the same continued runs
  ExpectCountsAddUp(s, OnAlarm::kStop);
  EXPECT_TRUE(fs::exists(dir / "stop/closed_loop.json"));
  EXPECT_TRUE(fs::exists(dir / "stop/tables/closed_loop_libero10.md"));

  // always + takeover of the scripted expert by the expert from step 4: its own success
  const ClosedLoopResult t = RunClosedLoop(Config("scripted", always, OnAlarm::kTakeover, dir / "takeover"));
  for (const ClosedLoopEpisode& e : t.episodes) {
    EXPECT_TRUE(e.success_continue) << e.id;
    EXPECT_TRUE(e.success_monitored) << e.id;
    EXPECT_EQ(e.verdict, "neutral");
    EXPECT_GT(e.expert_steps, 0);
  }
  ExpectCountsAddUp(t, OnAlarm::kTakeover);

  // always + replan on the chunked pi0 stand-in: the replayed prefix matched the snapshot (or
  // RunClosedLoop would have thrown), and replans are bounded
  ClosedLoopConfig rc = Config("pi0", Detector(dir, 256, -1.f, "always256.hns"), OnAlarm::kReplan, dir / "replan");
  rc.tasks = {0};
  rc.max_replans = 2;
  const ClosedLoopResult r = RunClosedLoop(rc);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes[0].alarm_step, 3);
  EXPECT_EQ(r.episodes[0].interventions, 2);
  ExpectCountsAddUp(r, OnAlarm::kReplan);
}

// Each episode's outcome is kept in OUT/episodes/ and read back rather than run again when its
// key (config and detector bytes) matches: a killed run resumes, and episodes run by another
// runner (an MPI rank) make the same result as a run from scratch.
TEST(ClosedLoop, EpisodesAreKeptResumedAndSharedBetweenRunners) {
  Dir dir("kept");
  const std::string always = Detector(dir, 64, -1.f, "always.hns");
  const ClosedLoopConfig c = Config("scripted", always, OnAlarm::kTakeover, dir / "a");
  const ClosedLoopResult a = RunClosedLoop(c);
  ASSERT_EQ(a.episodes.size(), 2u);
  nlohmann::json first = nlohmann::json::array();
  for (const ClosedLoopEpisode& e : a.episodes) {
    first.push_back(ToJson(e));
    EXPECT_EQ(ToJson(ClosedLoopEpisodeFromJson(ToJson(e))), ToJson(e));
    ASSERT_TRUE(fs::exists(dir / ("a/episodes/ep_" + std::to_string(e.id) + ".json")));
  }
  // a kept record is what a rerun reads: tamper with one, same key
  const std::string rec = dir / ("a/episodes/ep_" + std::to_string(a.episodes[1].id) + ".json");
  nlohmann::json j = nlohmann::json::parse(core::ReadFile(rec));
  j["episode"]["verdict"] = "tampered";
  core::WriteFileAtomic(rec, j.dump());
  EXPECT_EQ(RunClosedLoop(c).episodes[1].verdict, "tampered");
  // the key is content, not location: the folder and the detector copied elsewhere (another
  // node's mount, another run folder) still read the kept record
  fs::copy(dir / "a", dir / "moved", fs::copy_options::recursive);
  fs::copy_file(always, dir / "always_copy.hns");
  ClosedLoopConfig moved = c;
  moved.out = dir / "moved";
  moved.detector = dir / "always_copy.hns";
  EXPECT_EQ(RunClosedLoop(moved).episodes[1].verdict, "tampered");
  // another config is another key: the episode runs again
  ClosedLoopConfig c2 = c;
  c2.takeover_steps = 250;
  EXPECT_EQ(RunClosedLoop(c2).episodes[1].verdict, a.episodes[1].verdict);
  // a corrupt record runs again too
  core::WriteFileAtomic(rec, "{not json");
  EXPECT_EQ(RunClosedLoop(c).episodes[1].verdict, a.episodes[1].verdict);

  // another runner keeps episode 2 of a fresh folder, then the run does the rest
  ClosedLoopConfig b = c;
  b.out = dir / "b";
  {
    const ClosedLoopEpisodes rank(b, false);
    ASSERT_EQ(rank.Ids().size(), 2u);
    EXPECT_EQ(rank.Missing(), rank.Ids());
    rank.Run({rank.Ids()[1]});
    EXPECT_EQ(rank.Missing(), std::vector<int>{rank.Ids()[0]});
    EXPECT_THAT([&] { rank.Run({999}); }, ::testing::ThrowsMessage<Error>(HasSubstr("no episode 999")));
  }
  nlohmann::json second = nlohmann::json::array();
  for (const ClosedLoopEpisode& e : RunClosedLoop(b).episodes) second.push_back(ToJson(e));
  EXPECT_EQ(second, first);
}

// The summary's formulas on hand-made episodes.
TEST(ClosedLoop, SummaryKnownAnswers) {
  auto ep = [](bool cont, bool mon, int alarm, std::optional<int> onset) {
    ClosedLoopEpisode e;
    e.success_continue = cont;
    e.success_monitored = mon;
    e.alarm_step = alarm;
    e.interventions = alarm >= 0;
    e.onset_step = onset;
    return e;
  };
  // rescued (onset 60, alarm 20), harmful, neutral failure (onset 10, alarm 30), missed, clean
  const std::vector<ClosedLoopEpisode> eps = {ep(false, true, 20, 60), ep(true, false, 5, std::nullopt),
                                              ep(false, false, 30, 10), ep(false, false, -1, 7), ep(true, true, -1, std::nullopt)};
  const ClosedLoopSummary s = SummarizeClosedLoop(eps, OnAlarm::kTakeover, 20);
  EXPECT_EQ(s.alarms, 3);
  EXPECT_EQ(s.necessary, 2);
  EXPECT_EQ(s.unnecessary, 1);
  EXPECT_EQ(s.rescued, 1);
  EXPECT_EQ(s.harmful, 1);
  EXPECT_EQ(s.neutral, 1);
  EXPECT_EQ(s.missed, 1);
  EXPECT_EQ(s.clean, 1);
  EXPECT_DOUBLE_EQ(s.success_no_monitor, 2.0 / 5);
  EXPECT_DOUBLE_EQ(s.success_with_monitor, 2.0 / 5);
  EXPECT_DOUBLE_EQ(s.interventions_per_episode, 3.0 / 5);
  EXPECT_DOUBLE_EQ(s.unnecessary_rate, 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.rescue_rate, 1.0 / 2);
  EXPECT_DOUBLE_EQ(s.recovery_gain, (1.0 - 1.0) / 3);  // alarmed: 1 success either way
  EXPECT_EQ(s.lead_count, 2);
  EXPECT_DOUBLE_EQ(s.lead_seconds_mean, ((60 - 20) / 20.0 + (10 - 30) / 20.0) / 2);  // one early, one late
  const ClosedLoopSummary stop = SummarizeClosedLoop(eps, OnAlarm::kStop, 20);
  EXPECT_EQ(stop.rescued + stop.harmful + stop.neutral, 0);
  EXPECT_TRUE(std::isnan(stop.rescue_rate));
}

// The Monitor inside the loop alarms where the offline protocol would: at the first window of
// the detector's offline curve of the same episode that reaches the band.
TEST(ClosedLoop, MonitorAlarmsWhereTheOfflineCurveDoes) {
  Dir dir("offline");
  auto tasks = sim::SuiteTasks("libero10");
  const sim::Scene scene(*tasks[0]);
  sim::Env env(scene);
  policies::PolicyConfig pc;
  pc.embed_dim = policies::DefaultEmbedDim("pi0");  // what closed-loop runs
  auto policy = policies::MakePolicy("pi0", pc);
  const core::Episode ep = RunEpisode(env, *policy, 0, EpisodeSeed(0, "libero10", tasks[0]->Name(), 0), {}, 0);
  const std::string base = Detector(dir, 256, 2.f, "base.hns");
  auto loaded = detector::HideAndSeek::Load(base);
  const std::vector<float> curve = loaded.detector->Score(ep);
  ASSERT_GT(curve.size(), 4u);
  std::vector<float> sorted = curve;
  std::sort(sorted.begin(), sorted.end());
  const detector::Band band = detector::FixedBand(sorted[sorted.size() / 2]);  // the median: an alarm somewhere
  const int want = detector::FirstAlarm(curve, band);
  ASSERT_GE(want, 0);
  loaded.detector->Save(dir / "median.hns", band);
  ClosedLoopConfig c = Config("pi0", dir / "median.hns", OnAlarm::kStop, dir / "run");
  c.tasks = {0};
  const ClosedLoopResult r = RunClosedLoop(c);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes[0].alarm_window, want);
  EXPECT_EQ(r.episodes[0].alarm_step, 4 * want + 3);
  EXPECT_EQ(r.episodes[0].length_continue, ep.length);
  EXPECT_EQ(r.episodes[0].success_continue, ep.success);
}

// The assistance curve: a band per alpha calibrated on a dataset of the same suite and policy.
// (The functional band is not monotone in alpha: its modulation sigma comes from the curves
// within the conformal rank, so a larger alpha may reshape the band.) The sweep's point at the
// run's own alpha is the run itself; the references are there; baselines that do not apply are
// named.
TEST(ClosedLoop, SweepAtTheRunsAlphaIsTheRunWithItsReferences) {
  Dir dir("sweep");
  core::DatasetInfo info;
  info.suite = "libero10";
  info.policy = "pi0";
  info.embed_dim = 256;
  info.action_dim = 7;
  info.control_hz = 20;
  for (int t = 0; t < 10; ++t) info.tasks.push_back({t, "task" + std::to_string(t), "do it"});
  detector::SyntheticOptions so;
  so.episodes = 60;
  so.dim = 256;
  so.min_steps = 40, so.max_steps = 60;
  {
    core::DatasetWriter w(dir / "train", info);
    for (core::Episode& e : detector::MakeSyntheticEpisodes(so)) {
      e.task = e.id % 10;
      e.embeddings = (e.embeddings.array() * 0.01f + 1.f).matrix();  // far from the stand-in's: the monitors alarm
      e.actions = core::MatrixF::Zero(e.length, 7);
      if (!e.success) e.failure_type = core::FailureType::kOther;
      w.Write(e);
    }
  }
  ClosedLoopConfig c = Config("pi0", "", OnAlarm::kTakeover, dir / "run");
  c.train_data = dir / "train";
  c.train_epochs = 2;
  c.alpha = 0.5;
  c.sweep_alphas = {0.05, 0.5};
  c.sweep_methods = {"knn", "max-nll"};  // pi0 has no token statistics: max-nll is skipped
  const ClosedLoopResult r = RunClosedLoop(c);
  ASSERT_EQ(r.sweep.size(), 3u);
  EXPECT_EQ(r.sweep[0].method, "hide-and-seek");
  EXPECT_EQ(r.sweep[1].method, "knn");
  EXPECT_THAT(r.sweep[2].skipped, HasSubstr("token"));
  ASSERT_TRUE(r.oracle.has_value());
  const ClosedLoopSummary& same = r.sweep[0].points[1].summary;  // Hide-and-Seek at alpha 0.5 = the run's
  EXPECT_EQ(same.alarms, r.summary.alarms);
  EXPECT_EQ(same.interventions_per_episode, r.summary.interventions_per_episode);
  EXPECT_EQ(same.success_with_monitor, r.summary.success_with_monitor);
  EXPECT_EQ(same.necessary, r.summary.necessary);
  for (size_t m = 0; m < 2; ++m) {
    const auto& pts = r.sweep[m].points;
    ASSERT_EQ(pts.size(), 2u);
    for (const SweepPoint& p : pts) {
      EXPECT_EQ(p.summary.success_no_monitor, r.summary.success_no_monitor);
      EXPECT_EQ(p.summary.necessary + p.summary.unnecessary + p.summary.missed + p.summary.clean, p.summary.episodes);
    }
  }
  ASSERT_TRUE(r.sweep_table.has_value());
  EXPECT_EQ(r.sweep_table->rows.size(), 6u);  // no monitor, 2 x two alphas, the oracle
  EXPECT_TRUE(fs::exists(dir / "run/tables/assistance_libero10.json"));
  EXPECT_TRUE(fs::exists(dir / "run/detector.hns"));
  if (GnuplotAvailable()) {
    EXPECT_TRUE(fs::exists(r.figure));
  }
  // replan on the curve: each point replays its own replans; at the run's alpha Hide-and-Seek's
  // point is the run itself (its replans, interventions and outcomes), for every method the
  // interventions stay within the budget, and the counts add up
  c.out = dir / "replan";
  c.on_alarm = OnAlarm::kReplan;
  c.max_replans = 2;
  const ClosedLoopResult rp = RunClosedLoop(c);
  ASSERT_EQ(rp.sweep.size(), 3u);
  const ClosedLoopSummary& own = rp.sweep[0].points[1].summary;
  EXPECT_EQ(own.alarms, rp.summary.alarms);
  EXPECT_EQ(own.interventions_per_episode, rp.summary.interventions_per_episode);
  EXPECT_EQ(own.success_with_monitor, rp.summary.success_with_monitor);
  EXPECT_EQ(own.rescued, rp.summary.rescued);
  EXPECT_EQ(own.harmful, rp.summary.harmful);
  EXPECT_GT(rp.summary.alarms, 0);  // so that the replans were compared at all
  // later alarms replanned again (more interventions than first alarms), and the baseline alarmed
  EXPECT_GT(rp.summary.interventions_per_episode * rp.summary.episodes, double(rp.summary.alarms));
  EXPECT_GT(rp.sweep[1].points[1].summary.alarms, 0);
  for (size_t m = 0; m < 2; ++m)
    for (const SweepPoint& p : rp.sweep[m].points) {
      EXPECT_LE(p.summary.interventions_per_episode, 2.0);
      EXPECT_EQ(p.summary.rescued + p.summary.harmful + p.summary.neutral, p.summary.alarms);
      EXPECT_EQ(p.summary.success_no_monitor, rp.summary.success_no_monitor);
    }
  EXPECT_THAT(rp.sweep_table->title, HasSubstr("replan on every alarm (at most 2)"));
  c.on_alarm = OnAlarm::kTakeover;
  c.sweep_methods = {"telepathy"};
  EXPECT_THAT([&] { RunClosedLoop(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("telepathy")));
  // a baseline's config (the paper passes its tuned ones): checked before any episode
  c.out = dir / "configs";
  c.sweep_methods = {"mahalanobis"};
  c.sweep_configs = {{"knn", nlohmann::json::object()}};
  EXPECT_THAT([&] { RunClosedLoop(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("a config for knn, which is not among")));
  c.sweep_configs = {{"mahalanobis", {{"no_such_key", 1}}}};
  EXPECT_THAT([&] { RunClosedLoop(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("the config of mahalanobis")));
  EXPECT_FALSE(fs::exists(dir / "configs/closed_loop.json"));
}

TEST(ClosedLoop, BadInputFailsBeforeAnyEpisode) {
  Dir dir("bad");
  auto error_of = [](const ClosedLoopConfig& c) -> std::string {
    try {
      RunClosedLoop(c);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string d64 = Detector(dir, 64, 0.5f, "d64.hns");
  // a detector for another embedding dimension
  EXPECT_THAT(error_of(Config("pi0", d64, OnAlarm::kStop, dir / "a")), HasSubstr("64-dimensional embeddings, policy pi0 emits 256"));
  EXPECT_THAT([] { ParseOnAlarm("pray"); }, ::testing::ThrowsMessage<Error>(HasSubstr("'pray' (stop, takeover, replan)")));
  // replan for a policy without a plan to discard
  EXPECT_THAT(error_of(Config("scripted", d64, OnAlarm::kReplan, dir / "b")), HasSubstr("keeps no plan across steps"));
  // a band calibrated on another policy's rollouts
  CollectConfig cc;
  cc.suite = "libero10";
  cc.policy = "scripted";
  cc.tasks = {0};
  cc.episodes_per_task = 1;
  cc.out = dir / "scripted_data";
  cc.quiet = true;
  Collect(cc);
  ClosedLoopConfig other = Config("pi0", "", OnAlarm::kStop, dir / "c");
  other.train_data = cc.out;
  EXPECT_THAT(error_of(other), HasSubstr("calibration data of policy scripted on libero10; the closed loop runs pi0"));
  // a file without a band and nothing to calibrate it on
  detector::HideAndSeek::Load(d64).detector->Save(dir / "noband.hns");
  EXPECT_THAT(error_of(Config("scripted", dir / "noband.hns", OnAlarm::kStop, dir / "d")), HasSubstr("has no band"));
  // alpha that the file's band was not calibrated for
  ClosedLoopConfig alpha = Config("scripted", d64, OnAlarm::kStop, dir / "e");
  alpha.alpha = 0.1;
  EXPECT_THAT(error_of(alpha), HasSubstr("calibrated for alpha"));
  for (const char* out : {"a", "b", "c", "d", "e"}) EXPECT_FALSE(fs::exists(dir / (std::string(out) + "/closed_loop.json"))) << out;
}

}  // namespace
}  // namespace fdb::bench
