// The learned policies' network, files and trainer on tiny synthetic data (the simulator-backed
// overfitting test is in tests/bench/learned_rollout_test.cc).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "nn/gradcheck.h"
#include "nn/threads.h"
#include "policies/learned/inputs.h"
#include "policies/learned/learned_policy.h"
#include "policies/learned/model.h"
#include "policies/learned/policy_file.h"
#include "policies/learned/train.h"
#include "policies/registry.h"
#include "sim/registry.h"

namespace fdb::policies::learned {
namespace {

namespace fs = std::filesystem;
using nn::Mat;

// a test parameter: "openvla", "flow" (the MLP velocity network) or "flow-tokens"
std::string ArchOf(const std::string& param) { return param == "flow-tokens" ? "flow" : param; }
std::string FlowNetOf(const std::string& param) { return param == "flow-tokens" ? "tokens" : "mlp"; }

ModelConfig Tiny(const std::string& param) {
  ModelConfig c;
  c.arch = ArchOf(param);
  c.flow_net = FlowNetOf(param);
  c.image_size = 16;
  c.channels = {3, 4};
  c.kernels = {3, 3};
  c.strides = {2, 1};
  c.width = 8;
  c.trunk_layers = 2;
  c.word_dim = 4;
  c.vocab = 6;
  c.bins = 8;
  c.horizon = 2;
  c.flow_layers = 2;
  c.euler_steps = 3;
  return c;
}

Inputs RandomInputs(const ModelConfig& c, int B, core::Rng& rng) {
  Inputs in;
  for (int cam = 0; cam < c.cameras; ++cam) {
    in.images.emplace_back(3 * c.image_size * c.image_size, B);
    for (int64_t i = 0; i < in.images.back().size(); ++i) in.images.back().data()[i] = float(rng.Uniform(-1, 1));
  }
  in.proprio.resize(c.proprio_dim, B);
  for (int64_t i = 0; i < in.proprio.size(); ++i) in.proprio.data()[i] = float(rng.Normal());
  for (int b = 0; b < B; ++b) {
    std::vector<int32_t> w;
    for (int k = 0; k <= b % 3; ++k) w.push_back(rng.UniformInt(0, c.vocab - 1));
    in.words.push_back(w);
  }
  return in;
}

TEST(LearnedModel, ConfigJsonRoundTripsAndRejectsUnknownOrBadFields) {
  const ModelConfig c = Tiny("flow");
  const ModelConfig back = ModelConfigFromJson(ToJson(c));
  EXPECT_EQ(ToJson(back), ToJson(c));
  nlohmann::json j = ToJson(c);
  j["colour"] = 1;
  EXPECT_THROW(ModelConfigFromJson(j), Error);
  j = ToJson(c);
  j["arch"] = "diffusion";
  try {
    ModelConfigFromJson(j);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("arch"), std::string::npos) << e.what();
  }
  j = ToJson(c);
  j.erase("width");
  EXPECT_THROW(ModelConfigFromJson(j), Error);
  // image_samples: absent for the scene's multisampling (the files from before it), written
  // otherwise, and checked
  EXPECT_FALSE(ToJson(c).contains("image_samples"));
  EXPECT_EQ(back.image_samples, -1);
  ModelConfig none = c;
  none.image_samples = 0;
  j = ToJson(none);
  EXPECT_EQ(j.at("image_samples"), 0);
  EXPECT_EQ(ModelConfigFromJson(j).image_samples, 0);
  for (const nlohmann::json& bad : {nlohmann::json(17), nlohmann::json(-2), nlohmann::json("none")}) {
    j["image_samples"] = bad;
    EXPECT_THROW(ModelConfigFromJson(j), Error) << bad;
  }
  // flow_net: absent for the MLP (the files from before it keep their bytes), written for
  // tokens, and checked
  EXPECT_FALSE(ToJson(c).contains("flow_net"));
  const ModelConfig tokens = Tiny("flow-tokens");
  j = ToJson(tokens);
  EXPECT_EQ(j.at("flow_net"), "tokens");
  EXPECT_EQ(ModelConfigFromJson(j).flow_net, "tokens");
  j["flow_net"] = "transformer";
  EXPECT_THROW(ModelConfigFromJson(j), Error);
  j["flow_net"] = 3;
  EXPECT_THROW(ModelConfigFromJson(j), Error);
}

// the whole network (encoders, words, FiLM trunk and head) against central differences
class LearnedGradTest : public testing::TestWithParam<std::string> {};

TEST_P(LearnedGradTest, TrunkAndHeadGradientsMatchFiniteDifferences) {
  const ModelConfig c = Tiny(GetParam());
  const VlaNet net(c);
  std::vector<float> p(size_t(net.param_count()));
  net.Init(p.data(), 3);
  // FiLM starts at the identity; move it off so its gradient is exercised
  core::Rng rng(5, "test");
  for (float& v : p) v += 0.05f * float(rng.Normal());
  const int B = 3;
  const Inputs in = RandomInputs(c, B, rng);
  std::vector<int32_t> targets;
  for (int i = 0; i < B * c.action_dim; ++i) targets.push_back(rng.UniformInt(0, c.bins - 1));
  const int chunk = c.horizon * c.action_dim;
  Mat actions(chunk, B), eps(chunk, B);
  nn::Vec t(B);
  for (int64_t i = 0; i < actions.size(); ++i) {
    actions.data()[i] = float(rng.Uniform(-1, 1));
    eps.data()[i] = float(rng.Normal());
  }
  for (int b = 0; b < B; ++b) t[b] = 0.2f + 0.3f * b;
  auto run = [&](const std::vector<float>& params, float* grad) {
    VlaNet::Cache cache;
    const Mat& h = net.Trunk(params.data(), in, cache);
    Mat dh;
    double loss;
    if (c.arch == "openvla") {
      nn::CategoricalHead::Cache hc;
      loss = net.token_head()->Loss(params.data(), h, targets, hc, grad, grad ? &dh : nullptr);
    } else {
      nn::FlowHead::Cache hc;
      loss = net.flow_head()->LossGiven(params.data(), h, actions, eps, t, hc, grad, grad ? &dh : nullptr);
    }
    if (grad) net.TrunkBackward(params.data(), in, dh, cache, grad);
    return loss;
  };
  std::vector<float> g(p.size(), 0.f);
  run(p, g.data());
  auto loss = [&](const std::vector<float>& q) { return run(q, nullptr); };
  const auto res = nn::CheckGradient(loss, p, g, 600, 1e-2f);
  EXPECT_LT(res.rel_error, 2e-2) << "max abs " << res.max_abs_error;
  // a mis-scaled gradient is caught
  auto bad = g;
  for (size_t i = 0; i < bad.size(); i += 2) bad[i] *= 1.5f;
  EXPECT_GT(nn::CheckGradient(loss, p, bad, 600, 1e-2f).rel_error, 2e-2);
}

INSTANTIATE_TEST_SUITE_P(Archs, LearnedGradTest, testing::Values("openvla", "flow", "flow-tokens"),
                         [](const auto& info) { return FlowNetOf(info.param) == "tokens" ? std::string("flow_tokens") : info.param; });

TEST(LearnedInputs, WordsVocabularyAndShiftAugmentation) {
  const auto vocab = BuildVocab({"Put the bowl on the plate.", "open the drawer"});
  EXPECT_EQ(vocab.front(), "<unk>");
  EXPECT_EQ(vocab.size(), 8u);  // unk + bowl drawer on open plate put the
  const auto ids = WordIds(vocab, "put THE mug");
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(vocab[ids[0]], "put");
  EXPECT_EQ(vocab[ids[1]], "the");
  EXPECT_EQ(ids[2], 0);
  EXPECT_EQ(WordIds(vocab, ""), std::vector<int32_t>{0});
  // a shift of (pad, pad) is the identity; (pad + 1, pad) moves the picture one pixel left
  const int S = 8;
  std::vector<uint8_t> img(3 * S * S);
  for (size_t i = 0; i < img.size(); ++i) img[i] = uint8_t(i % 251);
  std::vector<float> a(3 * S * S), b(3 * S * S);
  ImageToInput(img.data(), S, a.data());
  ImageToInput(img.data(), S, b.data(), 4, Shift{4, 4});
  EXPECT_EQ(a, b);
  ImageToInput(img.data(), S, b.data(), 4, Shift{5, 4});
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x)
        EXPECT_EQ(b[(c * S + y) * S + x], a[(c * S + y) * S + std::min(x + 1, S - 1)]);
  EXPECT_FLOAT_EQ(a[0], img[0] * 2.f / 255.f - 1.f);
}

// a tiny demonstration folder with images, proprioception and actions
// an empty folder of that name under the test's temporary folder
std::string FreshDir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string WriteDemos(const std::string& name, int episodes, int length, int size,
                       const std::string& suite = "unit", int image_samples = -1) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  core::DatasetInfo info;
  info.suite = suite;
  if (image_samples >= 0) info.provenance["image_samples"] = image_samples;  // fdbench demos --image-samples
  info.policy = "scripted";
  info.embed_dim = 2;
  info.action_dim = 7;
  info.control_hz = 20;
  info.tasks = {{0, "pick", "pick up the red cube"}, {1, "place", "place the cube in the bowl"}};
  info.cameras = {"agentview", "eye_in_hand"};
  core::DatasetWriter w(dir, info);
  for (int e = 0; e < episodes; ++e) {
    core::Episode ep;
    ep.id = e;
    ep.task = e % 2;
    ep.seed = 100 + e;
    ep.success = true;
    ep.length = length;
    ep.instruction = info.tasks[e % 2].instruction;
    ep.embeddings = core::MatrixF::Zero(length, 2);
    ep.actions.resize(length, 7);
    ep.proprio = core::MatrixF(length, 10);
    core::ImagesU8 im;
    im.shape = {length, 2, size, size, 3};
    im.data.resize(size_t(im.size()));
    core::Rng rng(e, "demo");
    for (int t = 0; t < length; ++t) {
      for (int j = 0; j < 7; ++j) ep.actions(t, j) = float(std::sin(0.3 * t + j + e));
      ep.actions(t, 6) = t < length / 2 ? -1.f : 1.f;
      for (int j = 0; j < 10; ++j) (*ep.proprio)(t, j) = float(0.1 * t - 0.05 * j + e);
    }
    for (auto& v : im.data) v = uint8_t(rng.UniformInt(0, 255));
    ep.images = std::move(im);
    w.Write(ep);
  }
  return dir;
}

// the message of the Error that TrainPolicy(c) throws; a test failure naming `what` (and "")
// when it trains instead
std::string TrainError(const TrainConfig& c, const std::string& what) {
  try {
    TrainPolicy(c);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << what << " was accepted";
  return "";
}

TrainConfig TinyTrain(const std::string& param, const std::string& demos, const std::string& out) {
  TrainConfig c;
  c.arch = ArchOf(param);
  c.flow_net = FlowNetOf(param);
  c.demos = demos;
  c.epochs = 3;
  c.batch = 8;
  c.width = 16;
  c.trunk_layers = 2;
  c.horizon = 4;
  c.warmup_steps = 2;
  c.out = out;
  c.quiet = true;
  return c;
}

class LearnedTrainTest : public testing::TestWithParam<std::string> {};

TEST_P(LearnedTrainTest, SameBitsOnOneAndTwoThreadsAndAcrossAKillAndResume) {
  const std::string demos = WriteDemos("learned_demos_" + GetParam(), 4, 10, 16);
  const std::string dir = FreshDir("learned_train_" + GetParam());
  TrainConfig c = TinyTrain(GetParam(), demos, dir + "/one.policy");
  c.threads = 1;
  const TrainResult r1 = TrainPolicy(c);
  ASSERT_TRUE(r1.finished);
  ASSERT_EQ(r1.epoch_loss.size(), 3u);
  EXPECT_EQ(r1.samples, 40);
  c.threads = 2;
  c.out = dir + "/two.policy";
  TrainPolicy(c);
  // stopped after 4 steps (a checkpoint is left), then resumed to the end
  c.threads = 1;
  c.out = dir + "/resumed.policy";
  c.stop_after_steps = 4;
  const TrainResult part = TrainPolicy(c);
  EXPECT_FALSE(part.finished);
  EXPECT_TRUE(fs::exists(c.out + ".ckpt"));
  EXPECT_FALSE(fs::exists(c.out));
  c.stop_after_steps = 0;
  const TrainResult rest = TrainPolicy(c);
  EXPECT_TRUE(rest.finished);
  EXPECT_EQ(rest.resumed_from_step, 4);
  EXPECT_FALSE(fs::exists(c.out + ".ckpt"));
  const std::string arch = ArchOf(GetParam());
  const PolicyFile one = LoadPolicy(dir + "/one.policy", arch);
  const PolicyFile two = LoadPolicy(dir + "/two.policy", arch);
  const PolicyFile resumed = LoadPolicy(dir + "/resumed.policy", arch);
  EXPECT_EQ(one.model.flow_net, FlowNetOf(GetParam()));
  EXPECT_TRUE(one.params == two.params);
  EXPECT_TRUE(one.params == resumed.params);
  // nothing machine- or run-dependent is recorded: the files are the same bytes
  EXPECT_EQ(core::ReadFile(dir + "/one.policy"), core::ReadFile(dir + "/two.policy"));
  EXPECT_EQ(core::ReadFile(dir + "/one.policy"), core::ReadFile(dir + "/resumed.policy"));
  EXPECT_FALSE(one.training.contains("seconds"));
  EXPECT_FALSE(one.training.contains("threads"));
  EXPECT_FALSE(one.training.at("config").contains("demos"));
  // the recorded command is the canonical recipe, with placeholders for the folders
  TrainConfig canonical = TinyTrain(GetParam(), "ignored", "ignored");
  canonical.suite = "unit";
  const std::string command = one.training.at("command").get<std::string>();
  EXPECT_EQ(command, TrainCommand(canonical));
  EXPECT_NE(command.find("--demos DEMOS"), std::string::npos) << command;
  EXPECT_NE(command.find("--out OUT"), std::string::npos) << command;
  EXPECT_NE(command.find("--lr 0.0003 "), std::string::npos) << command;
  EXPECT_EQ(command.find("--jobs"), std::string::npos) << command;
  EXPECT_EQ(arch == "flow", command.find("--horizon 4 --execute-steps 0") != std::string::npos) << command;
  EXPECT_EQ(GetParam() == "flow-tokens", command.find("--flow-net tokens") != std::string::npos) << command;
  EXPECT_EQ(one.training.at("epoch_loss"), resumed.training.at("epoch_loss"));
  EXPECT_EQ(one.demos_hash, two.demos_hash);
  EXPECT_EQ(one.vocab, two.vocab);
  // training moved the weights and the loss fell
  EXPECT_LT(r1.epoch_loss.back(), r1.epoch_loss.front());
}

INSTANTIATE_TEST_SUITE_P(Archs, LearnedTrainTest, testing::Values("openvla", "flow", "flow-tokens"),
                         [](const auto& info) { return FlowNetOf(info.param) == "tokens" ? std::string("flow_tokens") : info.param; });

TEST(LearnedTrain, BadDemonstrationsAndOptionsFailNamingTheInput) {
  const std::string dir = testing::TempDir() + "/learned_bad";
  fs::remove_all(dir);
  fs::create_directories(dir + "/empty");
  auto expect_error = [](const TrainConfig& c, const std::string& needle) {
    const std::string said = TrainError(c, "the input of '" + needle + "'");
    EXPECT_NE(said.find(needle), std::string::npos) << said;
  };
  TrainConfig c = TinyTrain("openvla", dir + "/empty", dir + "/x.policy");
  expect_error(c, dir + "/empty");  // an empty folder: no dataset.json
  const std::string demos = WriteDemos("learned_bad_demos", 2, 6, 16);
  c.demos = demos;
  c.arch = "diffusion";
  expect_error(c, "--arch");
  c.arch = "openvla";
  c.flow_net = "tokens";
  expect_error(c, "--flow-net is for --arch flow");
  c.arch = "flow";
  c.flow_net = "transformer";
  expect_error(c, "--flow-net must be mlp or tokens");
  c.arch = "openvla";
  c.flow_net = "mlp";
  c.suite = "libero10";
  expect_error(c, "suite");
  c.suite = "";
  c.tasks = {7};
  expect_error(c, "no successful demonstration");
  c.tasks = {};
  // images of another size in one episode
  {
    const std::string mixed = WriteDemos("learned_bad_mixed", 2, 6, 16);
    core::DatasetInfo info = core::OpenDataset(mixed).info;
    core::DatasetWriter w(mixed, info);
    core::Episode ep = core::LoadEpisode(core::OpenDataset(mixed), core::OpenDataset(mixed).metas[0]);
    ep.id = 9;
    ep.images->shape = {6, 2, 24, 24, 3};
    ep.images->data.assign(size_t(ep.images->size()), 7);
    w.Write(ep);
    c.demos = mixed;
    expect_error(c, "episode 9");
  }
  // a NaN action in a demonstration's array on disk
  {
    const std::string nan = WriteDemos("learned_bad_nan", 2, 6, 16);
    const core::Dataset ds = core::OpenDataset(nan);
    const std::string path = nan + "/" + ds.metas[1].dir + "/actions.npy";
    std::string bytes = core::ReadFile(path);
    const float bad = std::nanf("");
    std::memcpy(&bytes[bytes.size() - 4 * 7 * 3], &bad, 4);
    core::WriteFileAtomic(path, bytes);
    c.demos = nan;
    // the dataset reader or the trainer names the episode's array
    const std::string said = TrainError(c, "a NaN action");
    EXPECT_NE(said.find("actions"), std::string::npos) << said;
  }
  EXPECT_FALSE(fs::exists(dir + "/x.policy"));
}

TEST(LearnedPolicyFile, RoundTripAndBadFilesFailNamingTheFile) {
  const std::string demos = WriteDemos("learned_file_demos", 2, 6, 16);
  const std::string dir = FreshDir("learned_file");
  TrainConfig c = TinyTrain("flow", demos, dir + "/flow.policy");
  c.epochs = 1;
  TrainPolicy(c);
  const PolicyFile f = LoadPolicy(c.out);
  EXPECT_EQ(f.model.arch, "flow");
  EXPECT_EQ(f.model.width, 16);
  EXPECT_EQ(f.execute_steps, 4);  // min(5, horizon 4)
  EXPECT_EQ(f.suite, "unit");
  EXPECT_EQ(f.training.at("config").at("epochs"), 1);
  SavePolicy(dir + "/copy.policy", f);
  EXPECT_EQ(core::ReadFile(dir + "/copy.policy"), core::ReadFile(c.out));
  auto expect_error = [&](const std::string& path, const std::string& needle, const std::string& arch = "") {
    try {
      LoadPolicy(path, arch);
      ADD_FAILURE() << "accepted " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(c.out, "architecture", "openvla");
  expect_error(dir + "/missing.policy", "missing.policy");
  const std::string bytes = core::ReadFile(c.out);
  core::WriteFileAtomic(dir + "/truncated.policy", bytes.substr(0, bytes.size() - 100));
  expect_error(dir + "/truncated.policy", "truncated");
  std::string corrupt = bytes;
  corrupt[corrupt.size() - 10] ^= 0x40;
  core::WriteFileAtomic(dir + "/corrupt.policy", corrupt);
  expect_error(dir + "/corrupt.policy", "checksum");
  core::WriteFileAtomic(dir + "/detector.policy", "FDBENCH-HIDE-AND-SEEK\n2\n{}\n");
  expect_error(dir + "/detector.policy", "magic");
  // another format version: rewrite the header with version 99
  {
    PolicyFile g = f;
    SavePolicy(dir + "/v.policy", g);
    std::string s = core::ReadFile(dir + "/v.policy");
    const std::string key = "\"format_version\":1";
    const size_t at = s.find(key);
    ASSERT_NE(at, std::string::npos);
    s.replace(at, key.size(), "\"format_version\":9");
    core::WriteFileAtomic(dir + "/v.policy", s);
    expect_error(dir + "/v.policy", "format version 9");
  }
}

TEST(LearnedTrain, DemosCommandSpellsTheRecipe) {
  nlohmann::json r = {{"suite", "libero10"}, {"per_task", 25}, {"seed", 0}, {"noise", 0.2}, {"image_size", 64}};
  EXPECT_EQ(DemosCommand(r),
            "fdbench demos --suite libero10 --per-task 25 --seed 0 --noise 0.2 --image-size 64 --out DEMOS");
  nlohmann::json r0 = r;
  r0["image_samples"] = 0;
  EXPECT_EQ(DemosCommand(r0),
            "fdbench demos --suite libero10 --per-task 25 --seed 0 --noise 0.2 --image-size 64 --image-samples 0 --out DEMOS");
  // hand-off demonstrations name their policy's weights by a placeholder (their hash is recorded)
  r["handoff"] = {{"policy", "openvla-bc"}, {"steps", {20, 300}}, {"weights_hash", "ab12"}};
  EXPECT_EQ(DemosCommand(r, "DEMOS2"),
            "fdbench demos --suite libero10 --per-task 25 --seed 0 --noise 0.2 --image-size 64 --handoff-policy "
            "openvla-bc --handoff-policy-file HANDOFF --handoff-steps 20,300 --out DEMOS2");
}

// more demonstration folders (hand-off demos) are trained on after the first, and recorded
TEST(LearnedTrain, MoreDemonstrationFoldersAreTrainedOnAndRecorded) {
  const std::string a = WriteDemos("learned_more_a", 2, 6, 16), b = WriteDemos("learned_more_b", 4, 5, 16);
  const std::string dir = FreshDir("learned_more");
  TrainConfig c = TinyTrain("openvla", a, dir + "/one.policy");
  c.epochs = 1;
  const TrainResult one = TrainPolicy(c);
  c.more_demos = {b};
  c.out = dir + "/two.policy";
  const TrainResult two = TrainPolicy(c);
  EXPECT_EQ(one.samples, 2 * 6);
  EXPECT_EQ(two.samples, 2 * 6 + 4 * 5);
  const PolicyFile f1 = LoadPolicy(dir + "/one.policy"), f2 = LoadPolicy(dir + "/two.policy");
  EXPECT_NE(f1.demos_hash, f2.demos_hash);
  EXPECT_EQ(f1.vocab, f2.vocab);  // the same suite's words
  // one folder records exactly what it did before more folders existed
  EXPECT_FALSE(f1.training.contains("more_demos"));
  EXPECT_FALSE(f1.training.at("config").contains("more_demos"));
  EXPECT_EQ(f1.training.at("command").get<std::string>().find("--more-demos"), std::string::npos);
  EXPECT_EQ(f2.training.at("config").at("more_demos"), 1);  // the count, not the folder
  EXPECT_NE(f2.training.at("command").get<std::string>().find("--demos DEMOS --more-demos DEMOS2 "), std::string::npos)
      << f2.training.at("command");
  EXPECT_EQ(f2.training.at("more_demos_commands").size(), 1u);
  EXPECT_NE(f2.training.at("more_demos_commands")[0].get<std::string>().find("--out DEMOS2"), std::string::npos);
  // a folder of another suite, and an empty name, are errors naming them
  c.more_demos = {WriteDemos("learned_more_other", 2, 6, 16, "libero10")};
  c.out = dir + "/bad.policy";
  const std::string said = TrainError(c, "a folder of another suite");
  EXPECT_NE(said.find("learned_more_other"), std::string::npos) << said;
  EXPECT_NE(said.find("'libero10'"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(c.out));
}

// demonstrations rendered without multisampling train a policy that records it (and is
// rendered so: LearnedPolicy::ImageSamples); folders of two counts do not mix
TEST(LearnedTrain, TheImagesMultisamplesGoFromTheDemonstrationsIntoThePolicyFile) {
  const std::string a = WriteDemos("learned_samples_a", 2, 6, 16, "unit", 0);
  const std::string b = WriteDemos("learned_samples_b", 2, 6, 16, "unit");
  const std::string dir = FreshDir("learned_samples");
  TrainConfig c = TinyTrain("flow", a, dir + "/zero.policy");
  c.epochs = 1;
  TrainPolicy(c);
  const PolicyFile f = LoadPolicy(c.out);
  EXPECT_EQ(f.model.image_samples, 0);
  EXPECT_EQ(LearnedPolicy("p", f).ImageSamples(), 0);
  EXPECT_NE(f.training.at("demos_command").get<std::string>().find("--image-samples 0 --out DEMOS"),
            std::string::npos)
      << f.training.at("demos_command");
  c.demos = b;
  c.out = dir + "/scene.policy";
  TrainPolicy(c);
  EXPECT_EQ(LoadPolicy(c.out).model.image_samples, -1);
  EXPECT_EQ(LearnedPolicy("p", LoadPolicy(c.out)).ImageSamples(), -1);
  // a fine-tune of that file onto images without multisampling: the same network, and the new
  // file is rendered as its demonstrations were
  {
    TrainConfig tune = c;
    tune.demos = a;
    tune.init = c.out;
    tune.out = dir + "/tuned.policy";
    TrainPolicy(tune);
    const PolicyFile t = LoadPolicy(tune.out);
    EXPECT_EQ(t.model.image_samples, 0);
    EXPECT_EQ(t.params.size(), LoadPolicy(c.out).params.size());
    const PolicyFile scene = LoadPolicy(c.out);
    EXPECT_EQ(t.training.at("init").at("command"), scene.training.at("command"));
    EXPECT_EQ(t.training.at("init").at("demos_command"), scene.training.at("demos_command"));
    EXPECT_EQ(t.training.at("init").at("demos_hash"), scene.demos_hash);
    EXPECT_NE(t.training.at("demos_command"), scene.training.at("demos_command"));
  }
  c.more_demos = {a};
  c.out = dir + "/mixed.policy";
  const std::string said = TrainError(c, "folders of two multisample counts");
  EXPECT_NE(said.find("learned_samples_a's images have 0 multisamples"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(c.out));
}

// --init fine-tunes a policy file on (more) demonstrations: its weights are the start, its
// normalisation is kept, and a network of another shape is refused
TEST(LearnedTrain, InitFineTunesAPolicyFileKeepingItsNormalisation) {
  const std::string a = WriteDemos("learned_init_a", 2, 6, 16), b = WriteDemos("learned_init_b", 4, 5, 16);
  const std::string dir = FreshDir("learned_init");
  TrainConfig c = TinyTrain("openvla", a, dir + "/base.policy");
  c.epochs = 1;
  TrainPolicy(c);
  const PolicyFile base = LoadPolicy(c.out);
  TrainConfig tune = c;
  tune.more_demos = {b};
  tune.init = c.out;
  tune.out = dir + "/tuned.policy";
  TrainPolicy(tune);
  TrainConfig scratch = tune;
  scratch.init.clear();
  scratch.out = dir + "/scratch.policy";
  TrainPolicy(scratch);
  const PolicyFile tuned = LoadPolicy(tune.out), fresh = LoadPolicy(scratch.out);
  // b's actions move the quantiles of a fresh fit, not the fine-tuned file's
  EXPECT_NE(fresh.actions.low(), base.actions.low());
  EXPECT_EQ(tuned.actions.low(), base.actions.low());
  EXPECT_EQ(tuned.actions.high(), base.actions.high());
  EXPECT_EQ(tuned.proprio_mean, base.proprio_mean);
  EXPECT_EQ(tuned.proprio_std, base.proprio_std);
  EXPECT_FALSE(tuned.params == base.params);
  // a tiny learning rate leaves the weights at the start: base's trained ones with --init, the
  // initialisation (which base's two AdamW steps of about 3e-4 left) without
  TrainConfig still = tune;
  still.lr = 1e-9f;
  still.out = dir + "/still.policy";
  TrainPolicy(still);
  TrainConfig still_fresh = still;
  still_fresh.init.clear();
  still_fresh.out = dir + "/still_fresh.policy";
  TrainPolicy(still_fresh);
  const PolicyFile kept = LoadPolicy(still.out), initial = LoadPolicy(still_fresh.out);
  ASSERT_EQ(kept.params.size(), base.params.size());
  float moved = 0, fresh_moved = 0;
  for (size_t i = 0; i < base.params.size(); ++i) {
    moved = std::max(moved, std::abs(kept.params[i] - base.params[i]));
    fresh_moved = std::max(fresh_moved, std::abs(initial.params[i] - base.params[i]));
  }
  EXPECT_LT(moved, 1e-6f);
  EXPECT_GT(fresh_moved, 1e-4f);
  // recorded: the start's weights hash, and the placeholder in the command
  EXPECT_EQ(tuned.training.at("init").at("weights_hash"),
            core::HashHex(reinterpret_cast<const char*>(base.params.data()), base.params.size() * sizeof(float)));
  EXPECT_EQ(tuned.training.at("init").at("command"), base.training.at("command"));
  EXPECT_NE(tuned.training.at("command").get<std::string>().find(" --init INIT "), std::string::npos);
  EXPECT_FALSE(tuned.training.at("config").contains("init"));
  // a word the starting file never saw cannot be fine-tuned on
  {
    const std::string green = WriteDemos("learned_init_green", 2, 5, 16);
    const core::Dataset ds = core::OpenDataset(green);
    core::DatasetWriter w(green, ds.info);
    core::Episode ep = core::LoadEpisode(ds, ds.metas[0]);
    ep.id = 9;
    ep.instruction = "pick up the green cube";
    w.Write(ep);
    TrainConfig bad = tune;
    bad.more_demos = {green};
    bad.out = dir + "/green.policy";
    const std::string said = TrainError(bad, "a new word");
    EXPECT_NE(said.find("no word 'green'"), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(bad.out));
  }
  // another network shape
  TrainConfig wide = tune;
  wide.width = 32;
  wide.out = dir + "/wide.policy";
  const std::string said = TrainError(wide, "a network of another width");
  EXPECT_NE(said.find("--init " + c.out), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(wide.out));
}

// width 1024 (the paper's larger embedding) works as 16 does
class LearnedPolicyTest : public testing::TestWithParam<int> {};

TEST_P(LearnedPolicyTest, ActsFromImagesWithTheDatasetContractsOutputs) {
  const int width = GetParam();
  const auto tasks = sim::SuiteTasks("libero10");
  const sim::Task* task = tasks.front().get();
  for (const std::string param : {"openvla", "flow", "flow-tokens"}) {
    const std::string arch = ArchOf(param);
    const std::string demos = WriteDemos("learned_act_demos_" + std::to_string(width), 2, 6, 16, "libero10");
    const std::string out = testing::TempDir() + "/learned_act_" + param + "_" + std::to_string(width) + ".policy";
    fs::remove(out);
    TrainConfig c = TinyTrain(param, demos, out);
    c.epochs = 1;
    c.width = width;
    TrainPolicy(c);
    LearnedPolicyOptions o;
    o.samples = 3;
    o.layers = true;
    auto policy = LearnedPolicy::FromFile("tiny", out, o);
    EXPECT_EQ(policy->ImageSize(), 16);
    EXPECT_EQ(policy->EmbedDim(), width);
    EXPECT_EQ(policy->NumLayers(), 2);
    sim::Observation obs;
    const std::string instruction = "pick up the red cube";
    obs.instruction = &instruction;
    for (int cam = 0; cam < 2; ++cam) {
      sim::Image im;
      im.width = im.height = 16;
      im.rgb.assign(16 * 16 * 3, uint8_t(40 + 80 * cam));
      obs.images.push_back(im);
    }
    auto run = [&](uint64_t seed) {
      std::vector<PolicyOutput> outs;
      policy->Reset(*task, seed);
      for (int t = 0; t < 6; ++t) outs.push_back(policy->Act(obs));
      return outs;
    };
    const auto a = run(1), b = run(1);
    for (int t = 0; t < 6; ++t) {
      EXPECT_EQ(a[t].embedding, b[t].embedding);
      EXPECT_EQ(a[t].embedding.size(), size_t(width));
      for (float v : a[t].embedding) EXPECT_TRUE(std::isfinite(v));
      ASSERT_TRUE(a[t].layers.has_value());
      EXPECT_EQ(a[t].layers->size(), 2u * width);
      for (double v : a[t].action) EXPECT_TRUE(v >= -1 && v <= 1);
      if (arch == "openvla") {
        ASSERT_TRUE(a[t].samples && a[t].token_prob && a[t].token_entropy);
        EXPECT_EQ(a[t].samples->size(), 3u * 7);
        for (float pr : *a[t].token_prob) EXPECT_TRUE(pr > 0 && pr <= 1);
      } else {
        // a 4-step chunk, all executed: inference at steps 0 and 4
        EXPECT_EQ(a[t].samples.has_value(), t % 4 == 0) << t;
        if (a[t].samples) {
          EXPECT_EQ(a[t].samples->size(), 3u * 4 * 7);
        }
        if (t % 4 != 0) {
          EXPECT_EQ(a[t].embedding, a[t - 1].embedding);
        }
      }
    }
    // images of the wrong size are an error naming the policy
    obs.images[1].width = 8;
    policy->Reset(*task, 1);
    EXPECT_THROW(policy->Act(obs), Error);
    // a task of another suite than the policy was trained on
    const auto vlab = sim::SuiteTasks("vlabench");
    try {
      policy->Reset(*vlab.front(), 1);
      ADD_FAILURE() << "a libero10 policy accepted a vlabench task";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("trained on suite 'libero10'"), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, LearnedPolicyTest, testing::Values(16, 1024));

// the registry's learned stand-ins: shipped or given weights, checked for architecture,
// suite and width
TEST(LearnedRegistry, LearnedStandinsLoadTheirWeightsAndRejectTheWrongOnes) {
  const std::string dir = FreshDir("learned_registry");
  auto train = [&](const std::string& arch, const std::string& suite) {
    const std::string out = dir + "/" + arch + "-" + suite + ".policy";
    TrainConfig c = TinyTrain(arch, WriteDemos("learned_registry_demos_" + suite, 2, 6, 16, suite), out);
    c.epochs = 1;
    TrainPolicy(c);
    return out;
  };
  const std::string ov = train("openvla", "libero10"), flow = train("flow", "libero10");
  const std::string unit = train("openvla", "unit");
  auto expect_error = [&](const std::string& name, PolicyConfig config, const std::string& needle) {
    try {
      MakePolicy(name, config);
      ADD_FAILURE() << name << " accepted " << config.weights;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  PolicyConfig c;
  c.embed_dim = 0;
  c.weights = ov;
  auto p = MakePolicy("openvla-bc", c);
  EXPECT_EQ(p->Name(), "openvla-bc");
  EXPECT_EQ(p->EmbedDim(), 16);
  EXPECT_EQ(p->NumSamples(), 10);  // N = 10 sampled actions per step
  c.embed_dim = 16;
  EXPECT_EQ(MakePolicy("openvla-bc", c)->EmbedDim(), 16);
  c.weights = flow;
  EXPECT_EQ(MakePolicy("pi0-bc", c)->Horizon(), 4);
  expect_error("openvla-bc", c, "architecture");
  expect_error("pi05-bc", c, "trained on suite 'libero10', not 'vlabench'");
  c.weights = unit;
  expect_error("openvla-bc", c, "not 'libero10'");
  c.weights = ov;
  c.embed_dim = 256;
  expect_error("openvla-bc", c, "has width 16");
  c.weights = dir + "/missing.policy";
  expect_error("openvla-bc", c, "missing.policy");
  // shipped weights that are absent: the error says how to make them
  const char* old = std::getenv("FDB_ASSETS");
  const std::string saved = old ? old : "";
  setenv("FDB_ASSETS", dir.c_str(), 1);
  expect_error("pi05-bc", PolicyConfig{0, false, ""}, "train-policies.sh");
  if (old) setenv("FDB_ASSETS", saved.c_str(), 1);
  else unsetenv("FDB_ASSETS");
  expect_error("openvla-xx", {}, "unknown policy 'openvla-xx'");
}

}  // namespace
}  // namespace fdb::policies::learned
