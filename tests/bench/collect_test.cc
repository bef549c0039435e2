#include "bench/collect.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

#include "bench/rollout.h"
#include "core/dataset.h"
#include "core/error.h"
#include "policies/scripted.h"
#include "sim/registry.h"
#include "sim/video.h"
#include "tests/bench/test_util.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;

using testutil::ReadBytes;
using testutil::TempDir;

CollectConfig Tiny(const std::string& out, int episodes, int jobs) {
  CollectConfig c;
  c.suite = "libero10";
  c.tasks = {0};
  c.policy = "scripted";
  c.episodes_per_task = episodes;
  c.seed = 2024;
  c.jobs = jobs;
  c.out = out;
  c.quiet = true;
  return c;
}

// the target: the scripted expert succeeds in at least 90 % of 50 seeded episodes
TEST(CollectTest, ScriptedPolicySucceedsInAtLeast90PercentOf50Episodes) {
  TempDir dir("success");
  CollectConfig c = Tiny(dir.str(), 50, 2);
  c.seed = 7;
  CollectSummary s = Collect(c);
  EXPECT_EQ(s.episodes, 50);
  EXPECT_GE(s.successes, 45) << "success rate " << s.successes * 2 << "%";
  // every episode is labelled by the predicate and bounded by the cap
  core::Dataset ds = core::OpenDataset(dir.str());
  for (const core::EpisodeMeta& m : ds.metas) {
    EXPECT_GT(m.length, 0);
    EXPECT_LE(m.length, 520);
    if (!m.success) {
      EXPECT_EQ(m.length, 520);
    }
  }
}

TEST(CollectTest, SameSeedGivesByteIdenticalArraysWithOneOrTwoJobs) {
  TempDir a("jobs1"), b("jobs2");
  Collect(Tiny(a.str(), 4, 1));
  Collect(Tiny(b.str(), 4, 2));
  core::Dataset da = core::OpenDataset(a.str()), db = core::OpenDataset(b.str());
  ASSERT_EQ(da.metas.size(), 4u);
  ASSERT_EQ(db.metas.size(), 4u);
  for (size_t i = 0; i < da.metas.size(); ++i) {
    EXPECT_EQ(da.metas[i].id, db.metas[i].id);
    EXPECT_EQ(da.metas[i].seed, db.metas[i].seed);
    EXPECT_EQ(da.metas[i].success, db.metas[i].success);
    for (const char* f : {"embeddings.npy", "actions.npy"}) {
      const std::string pa = a / (da.metas[i].dir + "/" + f), pb = b / (db.metas[i].dir + "/" + f);
      EXPECT_EQ(ReadBytes(pa), ReadBytes(pb)) << pa;
    }
  }
  // a different seed starts from the same stored initial state (as LIBERO's init files): the
  // deterministic expert repeats its rollout, a stochastic stand-in does not
  TempDir c("seed");
  CollectConfig other = Tiny(c.str(), 1, 1);
  other.seed = 99;
  Collect(other);
  core::Dataset dc = core::OpenDataset(c.str());
  EXPECT_EQ(ReadBytes(c / (dc.metas[0].dir + "/actions.npy")),
            ReadBytes(a / (da.metas[0].dir + "/actions.npy")));
  TempDir s1("standin1"), s2("standin2");
  CollectConfig v1 = Tiny(s1.str(), 1, 1), v2 = Tiny(s2.str(), 1, 1);
  v1.policy = v2.policy = "openvla";
  v2.seed = 99;
  Collect(v1);
  Collect(v2);
  core::Dataset d1 = core::OpenDataset(s1.str()), d2 = core::OpenDataset(s2.str());
  EXPECT_NE(ReadBytes(s1 / (d1.metas[0].dir + "/actions.npy")),
            ReadBytes(s2 / (d2.metas[0].dir + "/actions.npy")));
}

// the xArm's CUBE suite goes through the same collection on Bullet (issue 17): every array,
// label, onset and video the same bytes on one and two jobs
TEST(CollectTest, TheCubeSuiteOnBulletGivesTheSameBytesOnOneAndTwoJobs) {
  TempDir a("cube1"), b("cube2");
  CollectConfig c = Tiny(a.str(), 2, 1);
  c.suite = "cube";
  c.tasks = {0, 3};
  c.policy = "openvla";
  c.video_per_task = 1;
  c.video_size = 32;
  const CollectSummary one = Collect(c);
  c.jobs = 2;
  c.out = b.str();
  Collect(c);
  EXPECT_EQ(one.episodes, 4);
  EXPECT_EQ(one.videos, 2);
  core::Dataset da = core::OpenDataset(a.str()), db = core::OpenDataset(b.str());
  EXPECT_EQ(da.info.suite, "cube");
  ASSERT_EQ(da.metas.size(), db.metas.size());
  for (size_t i = 0; i < da.metas.size(); ++i) {
    const core::EpisodeMeta &x = da.metas[i], &y = db.metas[i];
    EXPECT_EQ(x.success, y.success);
    EXPECT_EQ(x.length, y.length);
    EXPECT_EQ(x.onset_step, y.onset_step);
    EXPECT_EQ(x.failure_type, y.failure_type);
    EXPECT_TRUE(x.success || x.onset_step.has_value()) << "a failure without an onset, episode " << x.id;
    for (const auto& f : fs::directory_iterator(a / x.dir))
      EXPECT_EQ(ReadBytes(f.path().string()), ReadBytes(b / (y.dir + "/" + f.path().filename().string())))
          << f.path();
    if (!x.video.empty()) {
      EXPECT_EQ(ReadBytes(a / x.video), ReadBytes(b / y.video)) << x.video;
    }
  }
}

TEST(CollectTest, RerunResumesAndSkipsCompleteEpisodes) {
  TempDir dir("resume"), fresh("fresh");
  CollectSummary first = Collect(Tiny(dir.str(), 2, 1));
  EXPECT_EQ(first.collected, 2);
  CollectSummary second = Collect(Tiny(dir.str(), 4, 2));
  EXPECT_EQ(second.collected, 2);
  EXPECT_EQ(second.episodes, 4);
  Collect(Tiny(fresh.str(), 4, 1));
  core::Dataset dr = core::OpenDataset(dir.str()), df = core::OpenDataset(fresh.str());
  ASSERT_EQ(dr.metas.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(ReadBytes(dir / (dr.metas[i].dir + "/embeddings.npy")),
              ReadBytes(fresh / (df.metas[i].dir + "/embeddings.npy")));
  }
  CollectSummary third = Collect(Tiny(dir.str(), 4, 2));
  EXPECT_EQ(third.collected, 0);
}

TEST(CollectTest, VideoIsWrittenForTheFirstEpisodesAndDecodes) {
  TempDir dir("video");
  CollectConfig c = Tiny(dir.str(), 2, 2);
  c.video_per_task = 1;
  c.video_size = 128;
  CollectSummary s = Collect(c);
  EXPECT_EQ(s.videos, 1);
  core::Dataset ds = core::OpenDataset(dir.str());
  ASSERT_EQ(ds.metas.size(), 2u);
  ASSERT_FALSE(ds.metas[0].video.empty());
  EXPECT_TRUE(ds.metas[1].video.empty());
  // one frame per executed step, plus a short hold on the final frame after a failure
  const int frames = sim::CountVideoFrames(dir / ds.metas[0].video);
  EXPECT_EQ(frames, ds.metas[0].length + (ds.metas[0].success ? 0 : 10));
}

TEST(CollectTest, LoadedEpisodesMatchTheManifestAndAreFinite) {
  TempDir dir("load");
  Collect(Tiny(dir.str(), 2, 1));
  core::Dataset ds = core::OpenDataset(dir.str());
  EXPECT_EQ(ds.info.embed_dim, 64);
  EXPECT_EQ(ds.info.action_dim, 7);
  EXPECT_EQ(ds.info.control_hz, 20);
  EXPECT_EQ(ds.info.provenance.at("command"), "collect");
  for (const core::EpisodeMeta& m : ds.metas) {
    core::Episode e = core::LoadEpisode(ds, m);
    EXPECT_EQ(e.embeddings.rows(), m.length);
    EXPECT_EQ(e.embeddings.cols(), 64);
    EXPECT_TRUE(e.embeddings.allFinite());
    EXPECT_LE(e.actions.cwiseAbs().maxCoeff(), 1.0f);
    // the embedding changes over the episode (it carries the policy's state)
    EXPECT_GT((e.embeddings.row(0) - e.embeddings.row(m.length - 1)).norm(), 1e-3);
  }
}

TEST(CollectTest, BadConfigIsAClearError) {
  TempDir dir("bad");
  CollectConfig c = Tiny(dir.str(), 1, 1);
  c.tasks = {42};
  EXPECT_THAT([&] { Collect(c); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("no task 42")));
  c = Tiny(dir.str(), 1, 1);
  c.policy = "gpt";
  EXPECT_THAT([&] { Collect(c); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("unknown policy 'gpt'")));
  c = Tiny(dir.str(), 0, 1);
  EXPECT_THROW(Collect(c), Error);
  c = Tiny("", 1, 1);
  EXPECT_THROW(Collect(c), Error);
  c = Tiny(dir.str(), 1, 1);
  c.suite = "libero99";
  EXPECT_THROW(Collect(c), Error);
  EXPECT_FALSE(fs::exists(dir / "dataset.json")) << "a rejected config wrote output";
}

TEST(CollectTest, ScriptedPolicyWalksThroughEveryPhaseOfThePlan) {
  auto tasks = sim::SuiteTasks("libero10");
  sim::Scene scene(*tasks[0]);
  sim::Env env(scene);
  policies::ScriptedPolicy policy({});
  env.Reset(1);
  policy.Reset(*tasks[0], 1);
  std::set<std::string> seen;
  int max_subgoal = 0;
  for (int t = 0; t < 520 && !env.Success(); ++t) {
    env.Step(policy.Act(env.Observe()).action);
    seen.insert(policy.phase());
    max_subgoal = std::max(max_subgoal, policy.subgoal());
  }
  EXPECT_TRUE(env.Success());
  EXPECT_EQ(max_subgoal, 1);
  for (const char* p : {"approach", "descend", "grasp", "lift", "carry", "lower", "release"}) {
    EXPECT_TRUE(seen.count(p)) << p;
  }
}

// Builds agree (issue 21, README "Same bytes on other machines"): 8 episodes of the openvla
// stand-in, recorded from the native (-march=native, AVX-512) build on AMD EPYC Zen 5. A generic
// x86-64 build (SSE2, no FMA) and the sanitizer build sum the embedding projection with other
// vector widths, so arrays differ in their last bits; the stored starts, every action token,
// outcome and length must still be the recording's, and the first step's embedding within 1e-5.
TEST(CrossBuild, OpenvlaStandinOutcomesAreTheNativeRecording) {
  struct Recorded {
    int task, id;
    bool success;
    int length;
    float embedding0[3];
  };
  const Recorded kNative[] = {
      {0, 0, true, 295, {-0.300968f, 0.826173f, 0.796240f}}, {0, 1, false, 520, {-0.312001f, 0.894840f, 0.812585f}},
      {0, 2, true, 284, {-0.387979f, 0.848059f, 0.778196f}}, {0, 3, true, 228, {-0.257513f, 0.877189f, 0.864176f}},
      {1, 4, false, 520, {-0.286105f, 0.547614f, 0.627769f}}, {1, 5, true, 244, {-0.213944f, 0.654356f, 0.549451f}},
      {1, 6, false, 520, {-0.274229f, 0.587484f, 0.561211f}}, {1, 7, false, 520, {-0.301244f, 0.575827f, 0.534372f}},
  };
  TempDir dir("crossbuild");
  CollectConfig c;
  c.suite = "libero10";
  c.tasks = {0, 1};
  c.policy = "openvla";
  c.episodes_per_task = 4;
  c.seed = 3;
  c.jobs = 2;
  c.out = dir.str();
  c.quiet = true;
  Collect(c);
  const core::Dataset ds = core::OpenDataset(dir.str());
  ASSERT_EQ(ds.metas.size(), 8u);
  for (const Recorded& r : kNative) {
    SCOPED_TRACE("episode " + std::to_string(r.id));
    const core::EpisodeMeta& m = ds.metas[size_t(r.id)];
    EXPECT_EQ(m.task, r.task);
    EXPECT_EQ(m.success, r.success);
    EXPECT_EQ(m.length, r.length);
    const core::Episode e = core::LoadEpisode(ds, m);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.embeddings(0, i), r.embedding0[i], 1e-5f) << i;
  }
}

}  // namespace
}  // namespace fdb::bench
