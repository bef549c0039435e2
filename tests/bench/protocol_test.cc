// The protocol's splits and the experiment engine: split sizes and determinism, bad task sets,
// cached fits, errors recorded in the result, known-answer metrics and the score export.
#include "bench/protocol.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <set>

#include "bench/experiment.h"
#include "core/error.h"
#include "core/random.h"
#include "core/files.h"
#include "core/npy.h"
#include "detector/scorer.h"
#include "detector/synthetic.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<core::Episode> Suite(int tasks, int per_task, int dim = 8) {
  detector::SyntheticOptions o;
  o.episodes = tasks * per_task;
  o.dim = dim;
  o.min_steps = 40;
  o.max_steps = 60;
  o.seed = 3;
  auto eps = detector::MakeSyntheticEpisodes(o);
  for (size_t i = 0; i < eps.size(); ++i) eps[i].task = int(i) / per_task;
  return eps;
}

std::vector<const core::Episode*> Ptrs(const std::vector<core::Episode>& eps) {
  std::vector<const core::Episode*> p;
  for (const auto& e : eps) p.push_back(&e);
  return p;
}

TEST(Protocol, SplitSizesDisjointAndDeterministic) {
  const auto eps = Suite(10, 50);
  const auto p = Ptrs(eps);
  const Split s = MakeSplit(p, {}, 0);
  EXPECT_EQ(s.seen_tasks.size(), 7u);
  EXPECT_EQ(s.unseen_tasks.size(), 3u);
  // the paper's counts: 210 / 35 / 105 and 150
  EXPECT_EQ(s.train.size(), 210u);
  EXPECT_EQ(s.calib.size(), 35u);
  EXPECT_EQ(s.eval_seen.size(), 105u);
  EXPECT_EQ(s.eval_unseen.size(), 150u);
  std::set<int> all;
  for (auto* v : {&s.train, &s.calib, &s.eval_seen, &s.eval_unseen})
    for (int i : *v) EXPECT_TRUE(all.insert(i).second) << "index " << i << " in two splits";
  EXPECT_EQ(all.size(), 500u);
  const std::set<int> unseen(s.unseen_tasks.begin(), s.unseen_tasks.end());
  for (int i : s.eval_unseen) EXPECT_TRUE(unseen.count(p[size_t(i)]->task));
  for (int i : s.train) EXPECT_FALSE(unseen.count(p[size_t(i)]->task));
  // same seed, same split (also when the episodes come in another order); other seeds differ
  auto shuffled = p;
  std::reverse(shuffled.begin(), shuffled.end());
  EXPECT_EQ(MakeSplit(p, {}, 0).ToJson(p), MakeSplit(shuffled, {}, 0).ToJson(shuffled));
  std::set<std::vector<int>> unseen_sets;
  for (uint64_t seed : SplitSeeds(3)) unseen_sets.insert(MakeSplit(p, {}, seed).unseen_tasks);
  EXPECT_GT(unseen_sets.size(), 1u);
}

TEST(Protocol, BadTaskSetsSayWhatToPass) {
  const auto nine = Suite(9, 10);
  EXPECT_THAT([&] { MakeSplit(Ptrs(nine), {}, 0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("--seen N --unseen M with N + M = 9")));
  ProtocolConfig six_three;
  six_three.seen_tasks = 6;
  EXPECT_NO_THROW(MakeSplit(Ptrs(nine), six_three, 0));
  const auto few = Suite(10, 2);
  EXPECT_THAT([&] { MakeSplit(Ptrs(few), {}, 0); }, ::testing::ThrowsMessage<Error>(HasSubstr("at least 3")));
  auto all_success = Suite(10, 10);
  for (auto& e : all_success) e.success = true, e.onset_step.reset();
  EXPECT_THAT([&] { MakeSplit(Ptrs(all_success), {}, 0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("both classes")));
}

TEST(Experiment, KnownAnswerMetricsUnderAFixedThreshold) {
  // 4 episodes: 0, 1 calibration/eval-seen successes, 2 a failure (eval seen), 3 unseen failure
  std::vector<core::Episode> eps(4);
  for (int i = 0; i < 4; ++i) {
    eps[size_t(i)].id = i;
    eps[size_t(i)].length = 8;
    eps[size_t(i)].success = i < 2;
    eps[size_t(i)].embeddings = core::MatrixF::Zero(8, 2);
  }
  eps[2].onset_step = 4;  // window 2 with w = 2
  eps[3].onset_step = 2;
  const auto p = Ptrs(eps);
  Split s;
  s.train = {0, 2};
  s.calib = {0};
  s.eval_seen = {1, 2};
  s.eval_unseen = {3};
  ScoreSet set;
  set.window = 2;
  set.curves = {{0.1f, 0.2f, 0.1f, 0.1f}, {0.1f, 0.6f, 0.2f, 0.1f}, {0.1f, 0.2f, 0.7f, 0.9f}, {0.3f, 0.4f, 0.45f, 0.8f}};
  EvalOptions eo;
  eo.threshold = Threshold::kFixed;
  eo.fixed = 0.5f;
  const SplitResult r = Evaluate(set, p, s, eo);
  // seen: success 1 alarms at window 1 (false alarm), failure 2 alarms at window 2
  EXPECT_DOUBLE_EQ(r.seen.tpr, 1.0);
  EXPECT_DOUBLE_EQ(r.seen.tnr, 0.0);
  EXPECT_DOUBLE_EQ(r.seen.bacc, 0.5);
  EXPECT_DOUBLE_EQ(r.seen.lag, 0.0);                  // alarm window 2 - onset window 2
  EXPECT_DOUBLE_EQ(r.seen.detection_time, 2.0 / 4);   // first alarm / windows
  EXPECT_DOUBLE_EQ(r.seen.twa, 0.5 * (1 - 0.5) + 0.0);
  // unseen: the failure alarms at window 3, onset window 1: lag 2
  EXPECT_DOUBLE_EQ(r.unseen.tpr, 1.0);
  EXPECT_DOUBLE_EQ(r.unseen.lag, 2.0);
  EXPECT_EQ(r.fallbacks, 0);
  // the split band from one calibration success (max 0.2) at alpha 0.5: threshold 0.2
  const detector::Band b = detector::FitSplitConformal({set.curves[0]}, 0.5);
  EXPECT_FLOAT_EQ(float(b.upper(0)), 0.2f);
  EXPECT_EQ(ThresholdName(Threshold::kSplit), std::string("split"));
}

// The logit score scale: known values and clamps; split conformal thresholds an order statistic
// of the calibration maxima, which a monotone map keeps, so its alarms are the same on both
// scales; a fixed threshold stays on the probability scale.
TEST(Experiment, LogitScaleKeepsRankBasedThresholdsAndChangesTheFunctionalBand) {
  ScoreSet one;
  one.window = 1;
  one.curves = {{0.5f, 0.0f, 1.0f, 0.88079708f}};
  const ScoreSet l = OnScale(one, ScoreScale::kLogit);
  EXPECT_FLOAT_EQ(l.curves[0][0], 0.0f);
  EXPECT_NEAR(l.curves[0][1], std::log(kLogitClamp / (1 - kLogitClamp)), 1e-4);
  EXPECT_NEAR(l.curves[0][2], -std::log(kLogitClamp / (1 - kLogitClamp)), 1e-3);
  EXPECT_NEAR(l.curves[0][3], 2.0, 1e-5);
  EXPECT_EQ(OnScale(one, ScoreScale::kProbability).curves, one.curves);

  const auto eps = Suite(10, 12);
  const auto p = Ptrs(eps);
  const Split s = MakeSplit(p, {}, 0);
  // successes saturate near 0 (1e-6 .. 3e-3), failures rise late
  core::Rng rng(9, "scale-test");
  ScoreSet set;
  set.window = 4;
  for (const auto* e : p) {
    std::vector<float> c(size_t((e->length + 3) / 4));
    for (size_t t = 0; t < c.size(); ++t)
      c[t] = e->success ? float(std::pow(10.0, rng.Uniform(-6.0, -2.5))) : float(t * 2 > c.size() ? rng.Uniform(0.02, 0.99) : 1e-4);
    set.curves.push_back(c);
  }
  for (Threshold kind : {Threshold::kSplit, Threshold::kFixed}) {
    EvalOptions prob, logit;
    prob.threshold = logit.threshold = kind;
    logit.scale = ScoreScale::kLogit;
    const SplitResult a = Evaluate(set, p, s, prob), b = Evaluate(set, p, s, logit);
    EXPECT_DOUBLE_EQ(a.seen.tpr, b.seen.tpr) << ThresholdName(kind);
    EXPECT_DOUBLE_EQ(a.seen.tnr, b.seen.tnr) << ThresholdName(kind);
    EXPECT_DOUBLE_EQ(a.unseen.bacc, b.unseen.bacc) << ThresholdName(kind);
  }
  EvalOptions logit;
  logit.scale = ScoreScale::kLogit;
  const SplitResult f = Evaluate(set, p, s), g = Evaluate(set, p, s, logit);
  EXPECT_TRUE(f.seen.tnr != g.seen.tnr || f.seen.tpr != g.seen.tpr || f.unseen.bacc != g.unseen.bacc)
      << "the functional band's standardisation depends on the scale";
}

TEST(Experiment, RunMethodCachesFitsAndRecordsErrors) {
  const auto eps = Suite(10, 6);
  const auto p = Ptrs(eps);
  const Split s = MakeSplit(p, {}, 1);
  const fs::path dir = fs::temp_directory_path() / ("fdb_exp_" + core::TempSuffix());
  RunContext ctx;
  ctx.cache_dir = dir.string();
  ctx.dataset_key = DatasetKey(p, "synthetic", "none");
  ctx.window = 4;
  const MethodRun maha{"Mahalanobis", "mahalanobis", nullptr, -1};
  // the work items of an MPI run are the calls not finished yet (bench/cluster.h)
  const std::string entry = CacheEntry(maha, s, p, ctx);
  EXPECT_EQ(fs::path(entry).parent_path(), dir);
  EXPECT_FALSE(Finished(maha, s, p, ctx));
  const ScoreSet a = RunMethod(maha, p, s, ctx);
  ASSERT_TRUE(a.ok()) << a.error << a.skipped;
  EXPECT_TRUE(fs::exists(entry + ".json") && fs::exists(entry + ".npy"));
  EXPECT_TRUE(Finished(maha, s, p, ctx));
  RunContext other = ctx;
  other.window = 8;  // another window is another entry
  EXPECT_NE(CacheEntry(maha, s, p, other), entry);
  EXPECT_FALSE(Finished(maha, s, p, other));
  EXPECT_TRUE(Finished({"STAC", "stac", nullptr, -1}, s, p, ctx)) << "a method that does not apply has nothing to run";
  ASSERT_EQ(a.curves.size(), p.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(a.curves[i].size(), size_t(detector::NumWindows(p[i]->length, 4)));
  size_t files = 0;
  for (auto& f : fs::directory_iterator(dir)) files += f.path().extension() == ".json";
  EXPECT_EQ(files, 1u);
  const ScoreSet b = RunMethod(maha, p, s, ctx);  // from the cache: same curves, same timing
  EXPECT_EQ(a.curves, b.curves);
  EXPECT_EQ(a.fit_seconds, b.fit_seconds);
  // a corrupt cache entry is recomputed, not trusted
  for (auto& f : fs::directory_iterator(dir))
    if (f.path().extension() == ".npy") core::WriteFileAtomic(f.path().string(), "garbage");
  const ScoreSet c = RunMethod(maha, p, s, ctx);
  EXPECT_EQ(a.curves, c.curves);
  // a method that throws is recorded, and a method that does not apply is skipped with a reason
  const ScoreSet bad = RunMethod({"k-NN", "knn", {{"k", 0}}, -1}, p, s, ctx);
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad.error, HasSubstr("k"));
  const ScoreSet skip = RunMethod({"STAC", "stac", nullptr, -1}, p, s, ctx);
  EXPECT_THAT(skip.skipped, HasSubstr("samples"));
  const ScoreSet no_layers = RunMethod({"layer 0", "mahalanobis", nullptr, 0}, p, s, ctx);
  EXPECT_THAT(no_layers.error, HasSubstr("--layers"));
  fs::remove_all(dir);
}

TEST(Experiment, ExportHoldsCurvesBandsAndAlarms) {
  const auto eps = Suite(10, 6);
  const auto p = Ptrs(eps);
  const Split s = MakeSplit(p, {}, 0);
  RunContext ctx;
  ctx.dataset_key = "k";
  ctx.window = 4;
  const ScoreSet set = RunMethod({"Mahalanobis", "mahalanobis", nullptr, -1}, p, s, ctx);
  ASSERT_TRUE(set.ok());
  const fs::path dir = fs::temp_directory_path() / ("fdb_export_" + core::TempSuffix());
  ExportScores(set, p, s, dir.string(), "mahalanobis");
  const core::NpyArray a = core::ReadNpy((dir / "mahalanobis.npy").string());
  ASSERT_EQ(a.shape.size(), 2u);
  EXPECT_EQ(a.shape[0], int64_t(p.size()));
  const auto j = nlohmann::json::parse(core::ReadFile((dir / "mahalanobis.json").string()));
  EXPECT_EQ(j.at("format"), "fdbench-scores");
  EXPECT_EQ(j.at("episodes").size(), p.size());
  EXPECT_EQ(j.at("bands").size(), 6u);  // seen and unseen x three alphas
  // every exported curve matches the scores (padding repeats the last value)
  for (size_t i = 0; i < p.size(); ++i)
    for (int64_t t = 0; t < a.shape[1]; ++t)
      EXPECT_EQ(a.f32[size_t(int64_t(i) * a.shape[1] + t)], set.curves[i][std::min(size_t(t), set.curves[i].size() - 1)]);
  // the alarms recorded are the ones the band gives
  const auto& band0 = j.at("bands")[0];
  const detector::Band b = FitBand(set, p, s, band0.at("evaluation") == "unseen", band0.at("alpha").get<double>());
  for (int i : s.eval_seen)
    EXPECT_EQ(band0.at("first_alarm_window").at(std::to_string(p[size_t(i)]->id)).get<int>(),
              detector::FirstAlarm(set.curves[size_t(i)], b));
  fs::remove_all(dir);
}

TEST(Experiment, SummarizeSkipsNaN) {
  const MeanSd m = Summarize({1.0, 3.0, std::nan("")});
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_NEAR(m.sd, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(m.n, 2);
  EXPECT_TRUE(std::isnan(Summarize({5.0}).sd));
}

}  // namespace
}  // namespace fdb::bench
