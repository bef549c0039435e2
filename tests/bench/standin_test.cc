// The stochastic stand-ins of issue 3 (policies/standins/): determinism, the shapes of what
// they expose to a monitor, simulator-observed onsets and both outcomes on a small fixed-seed
// set of episodes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "bench/collect.h"
#include "core/dataset.h"
#include "policies/registry.h"
#include "policies/policy.h"
#include "tests/bench/test_util.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;

using testutil::ReadBytes;
using testutil::TempDir;

CollectConfig Config(const std::string& policy, const std::string& suite, std::vector<int> tasks,
                     int episodes, const std::string& out) {
  CollectConfig c;
  c.suite = suite;
  c.tasks = std::move(tasks);
  c.policy = policy;
  c.episodes_per_task = episodes;
  c.seed = 11;
  c.jobs = 2;
  c.out = out;
  c.quiet = true;
  return c;
}

// what every stand-in episode must carry, whatever its outcome
void CheckEpisodes(const core::Dataset& ds, const std::string& policy, int* succ, int* fail) {
  const bool openvla = policy == "openvla";
  const int horizon = openvla ? 1 : 50, every = openvla ? 1 : 5;
  for (const core::EpisodeMeta& m : ds.metas) {
    SCOPED_TRACE(policy + " episode " + std::to_string(m.id));
    const core::Episode e = core::LoadEpisode(ds, m);
    const int64_t t = e.length;
    ASSERT_GT(t, 0);
    EXPECT_EQ(e.embeddings.rows(), t);
    EXPECT_EQ(e.embeddings.cols(), ds.info.embed_dim);
    EXPECT_TRUE(e.embeddings.allFinite());
    // an onset for every failure, none for any success
    if (e.success) {
      ++*succ;
      EXPECT_FALSE(e.onset_step.has_value());
      EXPECT_EQ(e.failure_type, core::FailureType::kNone);
    } else {
      ++*fail;
      ASSERT_TRUE(e.onset_step.has_value());
      EXPECT_GE(*e.onset_step, 0);
      EXPECT_LT(*e.onset_step, t);
      EXPECT_NE(e.failure_type, core::FailureType::kNone);
    }
    // N = 10 samples at every inference: each step (openvla) or every 5 steps (chunks of 50)
    ASSERT_TRUE(e.samples.has_value());
    const int64_t inferences = (t + every - 1) / every;
    EXPECT_THAT(e.samples->shape, ::testing::ElementsAre(inferences, 10, horizon, 7));
    ASSERT_EQ(static_cast<int64_t>(e.inference_steps.size()), inferences);
    for (int64_t k = 0; k < inferences; ++k) EXPECT_EQ(e.inference_steps[k], k * every);
    for (float v : e.samples->data) ASSERT_TRUE(std::isfinite(v) && std::abs(v) <= 1.0f);
    // token statistics: openvla only, 7 tokens over 256 bins
    EXPECT_EQ(e.token_prob.has_value(), openvla);
    if (openvla) {
      ASSERT_TRUE(e.token_entropy.has_value());
      EXPECT_EQ(e.token_prob->rows(), t);
      EXPECT_EQ(e.token_prob->cols(), 7);
      EXPECT_GT(e.token_prob->minCoeff(), 0.0f);
      EXPECT_LE(e.token_prob->maxCoeff(), 1.0f);
      EXPECT_GE(e.token_entropy->minCoeff(), 0.0f);
      EXPECT_LE(e.token_entropy->maxCoeff(), std::log(256.0f) + 1e-4f);
    }
  }
}

TEST(StandinTest, RegistryNamesTheStandins) {
  EXPECT_THAT(policies::PolicyNames(),
              ::testing::ElementsAre("scripted", "openvla", "pi0", "pi05", "openvla-bc", "pi0-bc", "pi05-bc",
                                     "pi05-cube-bc"));
  for (const char* name : {"openvla", "pi0", "pi05"}) {
    EXPECT_EQ(policies::MakePolicy(name, {256, false, ""})->Name(), name);
    EXPECT_EQ(policies::DefaultEmbedDim(name), 256);
    EXPECT_EQ(policies::StandsFor(name), name);
  }
  EXPECT_EQ(policies::DefaultEmbedDim("scripted"), 64);
  // a learned policy records its weights' width
  for (const char* name : {"openvla-bc", "pi0-bc", "pi05-bc"}) EXPECT_EQ(policies::DefaultEmbedDim(name), 0);
  EXPECT_EQ(policies::StandsFor("openvla-bc"), "openvla");
  EXPECT_EQ(policies::StandsFor("pi0-bc"), "pi0");
  EXPECT_EQ(policies::StandsFor("pi05-bc"), "pi05");
  EXPECT_EQ(policies::StandsFor("pi05-cube-bc"), "pi05");
  EXPECT_EQ(policies::PolicySuite("pi05-cube-bc"), "cube");
}

// same seed, same bytes, with one or two workers; layers average to the embedding
TEST(StandinTest, OpenVlaIsByteIdenticalWithOneOrTwoJobsAndItsLayersAverageToTheEmbedding) {
  TempDir a("jobs1"), b("jobs2");
  CollectConfig c = Config("openvla", "libero10", {1, 6}, 2, a.str());
  c.layers = true;
  c.jobs = 1;
  Collect(c);
  c.jobs = 2;
  c.out = b.str();
  Collect(c);
  const core::Dataset da = core::OpenDataset(a.str()), db = core::OpenDataset(b.str());
  ASSERT_EQ(da.metas.size(), 4u);
  ASSERT_EQ(db.metas.size(), 4u);
  for (size_t i = 0; i < da.metas.size(); ++i) {
    EXPECT_EQ(da.metas[i].success, db.metas[i].success);
    EXPECT_EQ(da.metas[i].onset_step, db.metas[i].onset_step);
    for (const char* f : {"embeddings.npy", "actions.npy", "layers.npy", "samples.npy",
                          "inference_steps.npy", "token_prob.npy", "token_entropy.npy"}) {
      EXPECT_EQ(ReadBytes(fs::path(a.str()) / da.metas[i].dir / f),
                ReadBytes(fs::path(b.str()) / db.metas[i].dir / f))
          << f;
    }
  }
  const core::Episode e = core::LoadEpisode(da, da.metas[0]);
  ASSERT_TRUE(e.layers.has_value());
  ASSERT_THAT(e.layers->shape, ::testing::ElementsAre(e.length, 8, 256));
  double worst = 0;
  for (int64_t t = 0; t < e.length; t += 17) {
    for (int64_t j = 0; j < 256; ++j) {
      double mean = 0;
      for (int64_t l = 0; l < 8; ++l) mean += e.layers->at({t, l, j}) / 8.0;
      worst = std::max(worst, std::abs(mean - e.embeddings(t, j)));
    }
  }
  EXPECT_LT(worst, 1e-5);
  int succ = 0, fail = 0;
  CheckEpisodes(da, "openvla", &succ, &fail);
}

// each stand-in: shapes, onsets, and both outcomes over a fixed-seed set
struct Case {
  const char* policy;
  const char* suite;
  std::vector<int> tasks;
  int episodes;
};

class StandinOutcomes : public ::testing::TestWithParam<Case> {};

TEST_P(StandinOutcomes, ExposeSamplesAndOnsetsAndBothOutcomesOccur) {
  const Case& k = GetParam();
  TempDir dir(std::string(k.policy) + "_outcomes");
  CollectConfig c = Config(k.policy, k.suite, k.tasks, k.episodes, dir.str());
  c.seed = 0;  // the calibration's seed: these episodes include both outcomes
  Collect(c);
  const core::Dataset ds = core::OpenDataset(dir.str());
  EXPECT_EQ(ds.info.embed_dim, 256);
  EXPECT_EQ(ds.info.policy, k.policy);
  int succ = 0, fail = 0;
  CheckEpisodes(ds, k.policy, &succ, &fail);
  EXPECT_GT(succ, 0);
  EXPECT_GT(fail, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Standins, StandinOutcomes,
    ::testing::Values(Case{"openvla", "libero10", {5, 7}, 2},
                      Case{"pi0", "libero10", {1, 3}, 2},
                      Case{"pi05", "vlabench", {2, 3}, 2}),
    [](const auto& info) { return std::string(info.param.policy); });

TEST(StandinTest, EmbedDim4096Works) {
  TempDir dir("d4096");
  CollectConfig c = Config("pi05", "vlabench", {0}, 1, dir.str());
  c.embed_dim = 4096;
  Collect(c);
  const core::Dataset ds = core::OpenDataset(dir.str());
  EXPECT_EQ(ds.info.embed_dim, 4096);
  const core::Episode e = core::LoadEpisode(ds, ds.metas[0]);
  EXPECT_EQ(e.embeddings.cols(), 4096);
  EXPECT_TRUE(e.embeddings.allFinite());
  EXPECT_FALSE(e.layers.has_value());  // not asked for
}

}  // namespace
}  // namespace fdb::bench
