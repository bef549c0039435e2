// Demonstrations with images: observation images in RunEpisode, DART noise, `fdbench demos`.
#include "bench/demos.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

#include "bench/rollout.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/random.h"
#include "policies/registry.h"
#include "policies/scripted.h"
#include "sim/init_states.h"
#include "sim/registry.h"
#include "tests/bench/test_util.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testutil::ReadBytes;
using testutil::TempDir;

// the scripted expert, asking for images of `size` and remembering what it saw and said
class Spy final : public policies::Policy {
 public:
  explicit Spy(int size, int samples = sim::kSceneSamples)
      : inner_(policies::PolicyConfig{}), size_(size), samples_(samples) {}
  std::string Name() const override { return "spy"; }
  int EmbedDim() const override { return inner_.EmbedDim(); }
  int ImageSize() const override { return size_; }
  int ImageSamples() const override { return samples_; }
  void Reset(const sim::Task& task, uint64_t seed) override { inner_.Reset(task, seed); }
  policies::PolicyOutput Act(const sim::Observation& obs) override {
    std::vector<std::pair<int, int>> dims;
    for (const sim::Image& im : obs.images) dims.emplace_back(im.width, im.height);
    if (seen.empty() && !obs.images.empty()) first_agentview = obs.images[0].rgb;
    seen.push_back(dims);
    policies::PolicyOutput out = inner_.Act(obs);
    actions.push_back(out.action);
    return out;
  }
  std::vector<std::vector<std::pair<int, int>>> seen;
  std::vector<sim::Action> actions;
  std::vector<uint8_t> first_agentview;

 private:
  policies::ScriptedPolicy inner_;
  int size_, samples_;
};

struct Libero0 {
  std::vector<std::unique_ptr<sim::Task>> tasks = sim::SuiteTasks("libero10");
  sim::Scene scene{*tasks[0]};
  sim::Env env{scene};
};

TEST(RolloutImages, PolicyThatAsksSeesBothCamerasAtItsSizeAndTheEpisodeKeepsThem) {
  Libero0 f;
  Spy spy(16);
  const core::Episode e = RunEpisode(f.env, spy, 0, 5);
  ASSERT_GT(e.length, 0);
  ASSERT_EQ(static_cast<int>(spy.seen.size()), e.length);
  for (const auto& dims : spy.seen) {
    EXPECT_EQ(dims, (std::vector<std::pair<int, int>>{{16, 16}, {16, 16}}));
  }
  ASSERT_TRUE(e.images);
  EXPECT_EQ(e.images->shape, (std::vector<int64_t>{e.length, 2, 16, 16, 3}));
  EXPECT_EQ(static_cast<int64_t>(e.images->data.size()), e.images->size());
  // real pictures: more than one colour in each camera's first frame
  for (int v = 0; v < 2; ++v) {
    const uint8_t* p = e.images->data.data() + v * 16 * 16 * 3;
    EXPECT_GT(std::set<uint8_t>(p, p + 16 * 16 * 3).size(), 4u) << sim::ObservationCameras()[v];
  }
  ASSERT_TRUE(e.proprio);
  EXPECT_EQ(e.proprio->rows(), e.length);
  EXPECT_EQ(e.proprio->cols(), sim::kProprioDim);
  EXPECT_EQ(e.instruction, f.env.instruction());
  EXPECT_FALSE(e.instruction.empty());
  // the first row is the first observation's proprioception
  f.env.Reset(5);
  const std::array<float, sim::kProprioDim> p0 = sim::Proprio(f.env.Observe());
  for (int i = 0; i < sim::kProprioDim; ++i) EXPECT_EQ((*e.proprio)(0, i), p0[i]) << i;
}

TEST(RolloutImages, NoImagesUnlessAskedAndTheSizeIsCapped) {
  Libero0 f;
  Spy none(0);
  const core::Episode e = RunEpisode(f.env, none, 0, 5);
  EXPECT_FALSE(e.images);
  for (const auto& dims : none.seen) EXPECT_TRUE(dims.empty());
  ASSERT_TRUE(e.proprio);  // always recorded
  EXPECT_EQ(e.proprio->rows(), e.length);
  Spy huge(kMaxImageSize + 1);
  EXPECT_THAT([&] { RunEpisode(f.env, huge, 0, 5); },
              ::testing::ThrowsMessage<Error>(HasSubstr("ImageSize() 129")));
  // a given renderer of another size than the policy's is an error, not a silent resize
  auto renderer = sim::MakeOsMesaRenderer(f.scene.model(), 32, 32);
  RolloutOptions options;
  options.camera_renderer = renderer.get();
  Spy small(16);
  EXPECT_THAT([&] { RunEpisode(f.env, small, 0, 5, options); },
              ::testing::ThrowsMessage<Error>(HasSubstr("asks for 16x16")));
}

// the first observation's agentview as `spy` sees it, through the rollout's own renderer
std::vector<uint8_t> FirstAgentview(Libero0& f, Spy& spy, const RolloutOptions& options = {}) {
  EpisodeStepper stepper(f.env, spy, 0, 5, options);
  stepper.Act();
  return spy.first_agentview;
}

TEST(RolloutImages, APolicyTrainedWithoutMultisamplingSeesItsImagesAndNoOthers) {
  Libero0 f;
  Spy scene_samples(32), none(32, 0), again(32, 0);
  const std::vector<uint8_t> a = FirstAgentview(f, scene_samples);
  const std::vector<uint8_t> b = FirstAgentview(f, none);
  ASSERT_EQ(a.size(), 32u * 32u * 3u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(FirstAgentview(f, again), b) << "deterministic";
  // the same picture with other edges: most pixels within a few levels, some far apart
  int near = 0, far = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const int diff = std::abs(int(a[i]) - int(b[i]));
    near += diff <= 4;
    far += diff > 30;
  }
  EXPECT_GT(near, static_cast<int>(a.size() * 6 / 10));
  EXPECT_GT(far, 0);
  // a caller's renderer of another count than the policy's is an error, both ways
  auto four = sim::MakeOsMesaRenderer(f.scene.model(), 32, 32);
  auto zero = sim::MakeOsMesaRenderer(f.scene.model(), 32, 32, 0);
  RolloutOptions with_four, with_zero;
  with_four.camera_renderer = four.get();
  with_zero.camera_renderer = zero.get();
  Spy none2(32, 0), scene2(32);
  EXPECT_THAT([&] { FirstAgentview(f, none2, with_four); },
              ::testing::ThrowsMessage<Error>(HasSubstr("multisamples 4 times, but policy spy was trained on images of 0")));
  EXPECT_THAT([&] { FirstAgentview(f, scene2, with_zero); },
              ::testing::ThrowsMessage<Error>(HasSubstr("multisamples 0 times")));
  Spy none3(32, 0);
  EXPECT_EQ(FirstAgentview(f, none3, with_zero), b) << "the caller's renderer of the policy's count";
}

TEST(RolloutImages, DartNoisePerturbsTheExecutedActionsAndRecordsTheCleanOnes) {
  Libero0 f;
  Spy noisy(0), clean(0);
  std::vector<sim::Action> executed, executed_clean;
  RolloutOptions options;
  options.action_noise = 0.2;
  options.noise_key = 77;
  options.executed_log = &executed;
  const core::Episode e = RunEpisode(f.env, noisy, 0, 5, options);
  ASSERT_EQ(static_cast<int>(executed.size()), e.length);
  ASSERT_EQ(static_cast<int>(noisy.actions.size()), e.length);
  int perturbed = 0;
  for (int t = 0; t < e.length; ++t) {
    for (int i = 0; i < 7; ++i) {
      // recorded: the expert's own action
      EXPECT_EQ(e.actions(t, i), static_cast<float>(noisy.actions[t][i]));
      EXPECT_LE(std::abs(executed[t][i]), 1.0);
    }
    EXPECT_EQ(executed[t][6], noisy.actions[t][6]) << "the gripper is never perturbed";
    for (int i = 0; i < 6; ++i) perturbed += executed[t][i] != noisy.actions[t][i];
  }
  EXPECT_GT(perturbed, 3 * e.length);  // most pose dimensions of most steps (some clip at +-1)
  // without noise the executed actions are the recorded ones, and the trajectory differs
  RolloutOptions plain;
  plain.executed_log = &executed_clean;
  const core::Episode c = RunEpisode(f.env, clean, 0, 5, plain);
  for (int t = 0; t < c.length; ++t) {
    for (int i = 0; i < 7; ++i) EXPECT_EQ(executed_clean[t][i], clean.actions[t][i]);
  }
  // the same start, so the first clean action agrees; later the noise has moved the arm
  for (int i = 0; i < 7; ++i) EXPECT_EQ(e.actions(0, i), c.actions(0, i));
  const int late = std::min(e.length, c.length) - 1;
  ASSERT_GT(late, 10);
  EXPECT_NE(e.proprio->row(late), c.proprio->row(late));
}

DemosConfig TinyDemos(const std::string& out, int jobs) {
  DemosConfig c;
  c.suite = "libero10";
  c.tasks = {0};
  c.per_task = 2;
  c.seed = 3;
  c.image_size = 16;
  c.jobs = jobs;
  c.out = out;
  c.quiet = true;
  return c;
}

TEST(DemosTest, ByteIdenticalWithOneOrTwoJobsAndResumable) {
  TempDir a("jobs1"), b("jobs2");
  const DemosSummary sa = Demos(TinyDemos(a.str(), 1));
  const DemosSummary sb = Demos(TinyDemos(b.str(), 2));
  EXPECT_EQ(sa.demos, 2);
  EXPECT_EQ(sb.demos, 2);
  EXPECT_EQ(sa.collected, 2);
  const core::Dataset da = core::OpenDataset(a.str()), db = core::OpenDataset(b.str());
  EXPECT_EQ(da.info.cameras, sim::ObservationCameras());
  EXPECT_EQ(da.info.provenance.at("command"), "demos");
  ASSERT_EQ(da.metas.size(), 2u);
  ASSERT_EQ(db.metas.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const core::EpisodeMeta& m = da.metas[i];
    EXPECT_EQ(m.id, static_cast<int>(i));
    EXPECT_TRUE(m.success);
    EXPECT_TRUE(m.has_images && m.has_proprio);
    EXPECT_FALSE(m.instruction.empty());
    EXPECT_EQ(m.seed, db.metas[i].seed);
    EXPECT_EQ(m.instruction, db.metas[i].instruction);
    for (const char* file : {"images.npy", "proprio.npy", "actions.npy", "embeddings.npy"}) {
      EXPECT_EQ(ReadBytes(a / (m.dir + "/" + file)), ReadBytes(b / (db.metas[i].dir + "/" + file)))
          << file;
    }
    const core::Episode e = core::LoadEpisode(da, m);
    EXPECT_EQ(e.images->shape, (std::vector<int64_t>{m.length, 2, 16, 16, 3}));
    // the seed reproduces the start: attempt order, so demo 0 is some attempt's seed
    bool found = false;
    for (int att = 0; att < 8; ++att) found |= m.seed == DemoSeed(3, "libero10", da.info.tasks[0].name, att);
    EXPECT_TRUE(found);
  }
  // a rerun writes nothing; other settings on the same folder are an error
  const DemosSummary again = Demos(TinyDemos(a.str(), 2));
  EXPECT_EQ(again.collected, 0);
  EXPECT_EQ(again.attempts, 0);
  DemosConfig other = TinyDemos(a.str(), 1);
  other.image_size = 32;
  EXPECT_THAT([&] { Demos(other); }, ::testing::ThrowsMessage<Error>(HasSubstr("image_size")));
  // the scene's multisampling is not recorded (the recipes from before it keep their
  // folders); another count is, and does not resume this folder
  EXPECT_FALSE(da.info.provenance.contains("image_samples"));
  other = TinyDemos(a.str(), 1);
  other.image_samples = 0;
  EXPECT_THAT([&] { Demos(other); }, ::testing::ThrowsMessage<Error>(HasSubstr("image_samples")));
}

// hand-off: the competence stand-in drives 5-40 steps, then the expert
DemosConfig HandoffDemos(const std::string& out, int jobs) {
  DemosConfig c = TinyDemos(out, jobs);
  c.handoff_policy = "openvla";  // no weights and no images: cheap
  c.handoff_min = 5;
  c.handoff_max = 40;
  return c;
}

TEST(DemosTest, HandoffDemosStartWhereThePolicyLeftOffWhateverTheJobs) {
  TempDir a("handoff1"), b("handoff2");
  const DemosSummary sa = Demos(HandoffDemos(a.str(), 1));
  const DemosSummary sb = Demos(HandoffDemos(b.str(), 2));
  EXPECT_EQ(sa.demos, 2);
  EXPECT_EQ(sb.demos, 2);
  EXPECT_TRUE(sa.short_tasks.empty());
  const core::Dataset da = core::OpenDataset(a.str()), db = core::OpenDataset(b.str());
  const nlohmann::json& h = da.info.provenance.at("handoff");
  EXPECT_EQ(h.at("policy"), "openvla");
  EXPECT_EQ(h.at("steps"), nlohmann::json({5, 40}));
  EXPECT_FALSE(h.contains("weights_hash"));  // a stand-in has none
  const std::string task_name = da.info.tasks[0].name;
  auto tasks = sim::SuiteTasks("libero10");
  const sim::Task& task = *tasks[0];
  auto scene = sim::MakeScene(task);
  auto env = sim::MakeEnvironment(task, scene.get());
  ASSERT_EQ(da.metas.size(), 2u);
  for (size_t i = 0; i < da.metas.size(); ++i) {
    const core::EpisodeMeta& m = da.metas[i];
    for (const char* file : {"images.npy", "proprio.npy", "actions.npy"})
      EXPECT_EQ(ReadBytes(a / (m.dir + "/" + file)), ReadBytes(b / (db.metas[i].dir + "/" + file))) << file;
    int attempt = -1;
    for (int att = 0; att < 16; ++att) {
      if (m.seed == HandoffDemoSeed(3, "libero10", task_name, att)) attempt = att;
      EXPECT_NE(m.seed, DemoSeed(3, "libero10", task_name, att)) << "a hand-off start is a plain demo's";
    }
    ASSERT_GE(attempt, 0);
    // the documented stream of the hand-off step; the stand-in's k steps from the same start
    // end where the demonstration begins
    const int k = core::Rng(3, "handoff/libero10/" + task_name, uint64_t(attempt)).UniformInt(5, 40);
    auto policy = policies::MakePolicy("openvla", {policies::DefaultEmbedDim("openvla"), false, ""});
    EpisodeStepper stepper(*env, *policy, 0, m.seed);
    for (int t = 0; t < k; ++t) {
      ASSERT_FALSE(stepper.done());
      stepper.Act();
      stepper.Execute();
    }
    const core::Episode e = core::LoadEpisode(da, m);
    EXPECT_TRUE(e.success);
    EXPECT_EQ(e.images->shape[0], e.length);
    EXPECT_LE(e.length + k, task.MaxSteps());
    const std::array<float, sim::kProprioDim> p = sim::Proprio(env->Observe());
    for (int j = 0; j < sim::kProprioDim; ++j) EXPECT_EQ((*e.proprio)(0, j), p[j]) << "proprio " << j;
  }
  // other hand-off settings on the same folder are refused
  DemosConfig other = HandoffDemos(a.str(), 1);
  other.handoff_max = 41;
  EXPECT_THAT([&] { Demos(other); }, ::testing::ThrowsMessage<Error>(HasSubstr("provenance.handoff")));
  other = TinyDemos(a.str(), 1);
  EXPECT_THAT([&] { Demos(other); }, ::testing::ThrowsMessage<Error>(HasSubstr("provenance.handoff")));
}

// a hand-off step at the episode's last step leaves the expert nothing to do: every attempt
// ends without a demonstration (the policy's own successes are not kept either), and after
// 8 N attempts the task is reported short instead of failing the run
// the images are the demonstrations' own, whatever the hand-off policy (a stand-in sees none)
TEST(DemosTest, HandoffDemosWithoutMultisamplingRecordItFromAStandin) {
  TempDir a("handoff_samples");
  DemosConfig c = HandoffDemos(a.str(), 2);
  c.per_task = 1;
  c.image_samples = 0;
  EXPECT_EQ(Demos(c).demos, 1);
  EXPECT_EQ(core::OpenDataset(a.str()).info.provenance.at("image_samples"), 0);
}

TEST(DemosTest, HandoffTaskWhoseAttemptsRunOutIsLeftShortAndNamed) {
  TempDir dir("handoff_short");
  const auto tasks = sim::SuiteTasks("vlabench");
  const sim::Task* shortest = tasks.at(0).get();  // the cheapest attempts
  for (const auto& t : tasks)
    if (t->MaxSteps() < shortest->MaxSteps()) shortest = t.get();
  DemosConfig c = TinyDemos(dir.str(), 2);
  c.suite = "vlabench";
  c.tasks = {shortest->Id()};
  c.per_task = 1;
  c.handoff_policy = "pi05";  // the competence stand-in: no weights, no images
  c.handoff_min = c.handoff_max = shortest->MaxSteps();
  const DemosSummary s = Demos(c);
  EXPECT_EQ(s.demos, 0);
  EXPECT_EQ(s.collected, 0);
  EXPECT_EQ(s.attempts, 8);
  const core::Dataset ds = core::OpenDataset(dir.str());
  ASSERT_EQ(s.short_tasks.size(), 1u);
  EXPECT_EQ(s.short_tasks[0], shortest->Name() + ": 0 of 1");
  EXPECT_TRUE(ds.metas.empty());
  EXPECT_EQ(s.successes, 0) << "an attempt counted a success without an expert part";
  EXPECT_LE(s.policy_done, 8);
}

TEST(DemosTest, StartsAreDistinctFromTheStoredEvaluationStarts) {
  for (const char* suite_name : {"libero10", "vlabench"}) {
    const std::string suite = suite_name;
    auto tasks = sim::SuiteTasks(suite);
    for (size_t k : {size_t{0}, tasks.size() - 1}) {
      const sim::Task& task = *tasks[k];
      const sim::Scene scene(task);
      const std::optional<sim::InitStates> stored = sim::LoadInitStates(scene);
      ASSERT_TRUE(stored) << task.Name();
      ASSERT_EQ(stored->count(), 50);
      std::vector<uint64_t> seeds;
      for (int att = 0; att < 4 * 25; ++att) seeds.push_back(DemoSeed(0, suite, task.Name(), att));
      const sim::InitStates demo = sim::SampleInitStates(scene, seeds);
      for (const auto& q : demo.qpos) {
        for (const auto& s : stored->qpos) EXPECT_NE(q, s) << task.Name();
      }
    }
  }
}

TEST(DemosTest, BadConfigIsAClearError) {
  TempDir dir("bad");
  DemosConfig c = TinyDemos(dir.str(), 1);
  c.image_size = 129;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("--image-size")));
  c = TinyDemos(dir.str(), 1);
  c.image_samples = 17;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("--image-samples must be in [0, 16], got 17")));
  c = TinyDemos(dir.str(), 1);
  c.noise = -0.1;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("--noise")));
  c = TinyDemos(dir.str(), 1);
  c.per_task = 0;
  EXPECT_THROW(Demos(c), Error);
  c = TinyDemos(dir.str(), 1);
  c.tasks = {42};
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("no task 42")));
  c = TinyDemos(dir.str(), 1);
  c.handoff_max = 10;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("need --handoff-policy")));
  c = HandoffDemos(dir.str(), 1);
  c.handoff_min = 50;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("LO <= HI")));
  c = HandoffDemos(dir.str(), 1);
  c.handoff_policy = "scripted";
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("another policy")));
  c.handoff_policy = "pi05-bc";  // shipped, on 64 px images of VLABench
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("sees 64 px images, not --image-size 16")));
  c.image_size = 64;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr(
                                     "trained on images of 0 multisamples (-1: the scene's), not --image-samples -1")));
  c.image_samples = 0;
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("trained on suite 'vlabench'")));
  c.handoff_policy = "no-such-policy";
  EXPECT_THAT([&] { Demos(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("no-such-policy")));
  EXPECT_FALSE(fs::exists(dir / "dataset.json")) << "a rejected config wrote output";
}

}  // namespace
}  // namespace fdb::bench
