// The shipped learned stand-ins (assets/policies/*.policy). pi05-bc, openvla-bc and pi0-bc: each loads
// its weights, acts deterministically given a seed, keeps the dataset manifest's shapes with
// finite values, and reproduces a small fixed set of episodes from stored starts (outcome,
// length and the first step's embedding), so an accidental change of weights, preprocessing or
// rendering is caught. The expected values were recorded from the shipped files
// (scripts/train-policies.sh makes them); a deliberate retraining updates them here.
// pi05-cube-bc is not shipped yet: asking for it is an error that says how to train it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/collect.h"
#include "bench/rollout.h"
#include "core/dataset.h"
#include "core/error.h"
#include "policies/registry.h"
#include "sim/env.h"
#include "sim/registry.h"
#include "sim/scene.h"

namespace fdb::bench {
namespace {

struct Recorded {
  int task, start;
  bool success;
  int length;
  std::array<float, 4> embedding0;  // the first step's embedding, dimensions 0..3
};

// seed 0 of collection: EpisodeSeed(0, suite, task, start) from stored start `start`;
// recorded on AMD EPYC Zen 5 (an AVX-512 build). openvla-bc on libero10: one success and one
// failure at the 520-step cap; pi0-bc the same; pi05-bc on vlabench.
const Recorded kOpenVla[] = {  // fine-tuned onto images without multisampling (2026-12-25)
    {0, 0, true, 189, {6.522725f, -26.495127f, 13.709385f, -21.882351f}},
    {9, 0, false, 520, {2.582065f, -14.348177f, 7.273361f, -8.465380f}},
};
const Recorded kPi0[] = {  // the same; task 1 start 0 succeeds since, so the failure is task 0 start 1
    {0, 0, true, 204, {0.870187f, 0.755814f, 1.579341f, 3.475344f}},
    {0, 1, false, 520, {0.815210f, 0.863389f, 1.476385f, 3.367736f}},
};
const Recorded kPi05[] = {  // the weights of 2026-12-24 ("Seventh round": images without multisampling)
    {7, 0, true, 40, {0.747434f, 0.406413f, 1.189979f, 0.481357f}},
    {7, 1, true, 39, {0.714134f, 0.310793f, 1.157364f, 0.449272f}},
    {2, 0, true, 37, {0.224754f, 0.248726f, 0.896786f, 0.310908f}},
    {0, 0, false, 200, {0.526373f, 0.020806f, 0.928189f, 0.374415f}},
};

#if defined(__AVX512F__)
constexpr bool kRecordingIsa = true;
#else
constexpr bool kRecordingIsa = false;
#endif

core::Episode RunRecorded(const Recorded& r, policies::Policy& policy, const std::string& suite = "vlabench") {
  const auto tasks = sim::SuiteTasks(suite);
  const sim::Task& task = *tasks.at(r.task);
  const sim::Scene scene(task);
  sim::Env env(scene);
  return RunEpisode(env, policy, 0, EpisodeSeed(0, suite, task.Name(), r.start), {}, r.start);
}

// the first step's embedding within 1e-3 (one rendered frame and one network pass: Eigen's
// packet reductions change the last bits with the vector width); outcome and length exactly
// where the build's vector width is the recording's, since a closed loop of up to 520 steps
// amplifies those bits; and the manifest's shapes (docs/rollout-format.md), finite
void ExpectRecorded(const Recorded& r, const core::Episode& e, const policies::Policy& policy,
                    const std::vector<int64_t>& samples_shape) {
  std::printf("{%d, %d, %s, %d, {%.6ff, %.6ff, %.6ff, %.6ff}},\n", r.task, r.start, e.success ? "true" : "false",
              e.length, e.embeddings(0, 0), e.embeddings(0, 1), e.embeddings(0, 2), e.embeddings(0, 3));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(e.embeddings(0, i), r.embedding0[i], 1e-3f) << i;
  if (kRecordingIsa) {
    EXPECT_EQ(e.success, r.success);
    EXPECT_EQ(e.length, r.length);
  } else {
    std::printf("outcome and length not compared: this build is not AVX-512, the recording's\n");
  }
  EXPECT_EQ(policy.EmbedDim(), 256);
  EXPECT_EQ(e.embeddings.rows(), e.length);
  EXPECT_EQ(e.embeddings.cols(), 256);
  EXPECT_TRUE(e.embeddings.allFinite());
  EXPECT_LE(e.actions.cwiseAbs().maxCoeff(), 1.0f);
  ASSERT_TRUE(e.samples.has_value());
  EXPECT_EQ(e.samples->shape, samples_shape);
  for (float v : e.samples->data) ASSERT_TRUE(std::isfinite(v));
}

TEST(LearnedStandins, Pi05bcReproducesItsRecordedEpisodesWithTheManifestsShapes) {
  for (const Recorded& r : kPi05) {
    SCOPED_TRACE("task " + std::to_string(r.task) + " start " + std::to_string(r.start));
    auto policy = policies::MakePolicy("pi05-bc", {0, false, ""});
    EXPECT_EQ(policy->ImageSamples(), 0);  // trained on images without multisampling
    const core::Episode e = RunRecorded(r, *policy);
    // N = 10 chunks of 10 actions per inference, one inference every 5 steps
    ExpectRecorded(r, e, *policy, {(e.length + 4) / 5, 10, 10, 7});
    EXPECT_FALSE(e.token_prob.has_value());
  }
}

TEST(LearnedStandins, OpenVlabcReproducesItsRecordedEpisodesWithTheManifestsShapes) {
  for (const Recorded& r : kOpenVla) {
    SCOPED_TRACE("task " + std::to_string(r.task) + " start " + std::to_string(r.start));
    auto policy = policies::MakePolicy("openvla-bc", {0, false, ""});
    EXPECT_EQ(policy->ImageSamples(), 0);  // fine-tuned onto images without multisampling
    const core::Episode e = RunRecorded(r, *policy, "libero10");
    // N = 10 sampled actions every step; 7 tokens' probabilities and entropies every step
    ExpectRecorded(r, e, *policy, {e.length, 10, 1, 7});
    ASSERT_TRUE(e.token_prob.has_value() && e.token_entropy.has_value());
    EXPECT_EQ(e.token_prob->rows(), e.length);
    EXPECT_EQ(e.token_prob->cols(), 7);
    EXPECT_GT(e.token_prob->minCoeff(), 0.0f);
    EXPECT_LE(e.token_prob->maxCoeff(), 1.0f);
    EXPECT_TRUE(e.token_entropy->allFinite());
  }
}

TEST(LearnedStandins, Pi0bcReproducesItsRecordedEpisodesWithTheManifestsShapes) {
  for (const Recorded& r : kPi0) {
    SCOPED_TRACE("task " + std::to_string(r.task) + " start " + std::to_string(r.start));
    auto policy = policies::MakePolicy("pi0-bc", {0, false, ""});
    EXPECT_EQ(policy->ImageSamples(), 0);  // fine-tuned onto images without multisampling
    const core::Episode e = RunRecorded(r, *policy, "libero10");
    // N = 10 chunks of 50 actions per inference, one inference every 5 steps
    ExpectRecorded(r, e, *policy, {(e.length + 4) / 5, 10, 50, 7});
    EXPECT_FALSE(e.token_prob.has_value());
  }
}

TEST(LearnedStandins, SameSeedSameEpisode) {
  const Recorded* shortest = &kPi05[0];
  for (const Recorded& r : kPi05)
    if (r.length < shortest->length) shortest = &r;
  auto a = policies::MakePolicy("pi05-bc", {0, false, ""});
  auto b = policies::MakePolicy("pi05-bc", {0, false, ""});
  const core::Episode ea = RunRecorded(*shortest, *a), eb = RunRecorded(*shortest, *b);
  ASSERT_EQ(ea.length, eb.length);
  EXPECT_TRUE(ea.embeddings == eb.embeddings);
  EXPECT_TRUE(ea.actions == eb.actions);
  EXPECT_EQ(ea.samples->data, eb.samples->data);
}

// fdbench collect with a learned policy: the weights' hash in the provenance, and the camera
// images it saw kept only with --images
TEST(LearnedStandins, CollectRecordsTheWeightsAndKeepsImagesOnlyWhenAsked) {
  for (const bool images : {false, true}) {
    CollectConfig c;
    c.suite = "vlabench";
    c.policy = "pi05-bc";
    c.tasks = {7};
    c.episodes_per_task = 1;
    c.images = images;
    c.out = testing::TempDir() + "/learned_collect_" + std::to_string(images);
    std::filesystem::remove_all(c.out);
    c.quiet = true;
    const CollectSummary s = Collect(c);
    EXPECT_EQ(s.episodes, 1);
    EXPECT_GT(s.times.steps, 0);
    EXPECT_GT(s.times.cameras, 0);
    EXPECT_GT(s.times.policy, 0);
    const core::Dataset ds = core::OpenDataset(c.out);
    EXPECT_EQ(ds.info.provenance.at("policy_weights"), "policies/pi05-bc.policy");
    EXPECT_EQ(ds.info.provenance.at("policy_weights_hash").get<std::string>().size(), 16u);
    EXPECT_EQ(ds.info.embed_dim, 256);
    const core::Episode e = core::LoadEpisode(ds, ds.metas.at(0));
    EXPECT_EQ(e.images.has_value(), images);
    if (images) {
      EXPECT_EQ(e.images->shape, (std::vector<int64_t>{e.length, 2, 64, 64, 3}));
    }
  }
}

// sim/render.h: the renderer rasterises on the calling thread (LP_NUM_THREADS=0) unless told
// otherwise, because Mesa's own pool only costs time here; the images a policy sees, and so
// everything it records, must not depend on that. One 37-step episode under each setting.
TEST(LearnedStandins, CameraImagesAndEpisodesDoNotDependOnMesasThreadCount) {
  const std::string base = testing::TempDir() + "/lp_threads_" + std::to_string(::getpid());
  std::filesystem::remove_all(base);
  for (const char* threads : {"0", "2"}) {
    const std::string cmd = std::string("LP_NUM_THREADS=") + threads + " " + FDBENCH_BINARY +
                            " collect --suite vlabench --policy pi05-bc --task 2 --episodes 1 --images --quiet --out " +
                            base + "/" + threads + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  const core::Dataset a = core::OpenDataset(base + "/0"), b = core::OpenDataset(base + "/2");
  ASSERT_EQ(a.metas.size(), 1u);
  ASSERT_EQ(b.metas.size(), 1u);
  const core::Episode ea = core::LoadEpisode(a, a.metas[0]), eb = core::LoadEpisode(b, b.metas[0]);
  if (kRecordingIsa) {
    EXPECT_EQ(ea.length, 37);  // kPi05's {2, 0, true, 37}: that start, as recorded
  }
  ASSERT_EQ(ea.length, eb.length);
  ASSERT_TRUE(ea.images.has_value() && eb.images.has_value());
  EXPECT_EQ(ea.images->data, eb.images->data);
  EXPECT_TRUE(ea.embeddings == eb.embeddings);
  EXPECT_TRUE(ea.actions == eb.actions);
  std::filesystem::remove_all(base);
}

TEST(LearnedStandins, UnshippedPoliciesSayHowToTrainThem) {
  for (const char* name : {"pi05-cube-bc"}) {
    try {
      policies::MakePolicy(name, {0, false, ""});
      ADD_FAILURE() << name << " loaded: ship it and record its episodes here";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("scripts/train-policies.sh"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace fdb::bench
