#include "policies/learned/learned_policy.h"

#include <algorithm>

#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "nn/action_codec.h"
#include "policies/learned/inputs.h"

namespace fdb::policies::learned {

using nn::Mat;

LearnedPolicy::LearnedPolicy(std::string name, PolicyFile file, LearnedPolicyOptions options)
    : name_(std::move(name)), file_(std::move(file)), options_(options), net_(file_.model) {
  FDB_CHECK(options_.samples >= 0);
  FDB_CHECK(static_cast<int64_t>(file_.params.size()) == net_.param_count());
}

std::unique_ptr<LearnedPolicy> LearnedPolicy::FromFile(const std::string& name, const std::string& path,
                                                       LearnedPolicyOptions options,
                                                       const std::string& expect_arch) {
  return std::make_unique<LearnedPolicy>(name, LoadPolicy(path, expect_arch), options);
}

std::string LearnedPolicy::WeightsHash() const {
  return core::HashHex(reinterpret_cast<const char*>(file_.params.data()), file_.params.size() * sizeof(float));
}

void LearnedPolicy::Reset(const sim::Task& task, uint64_t seed) {
  if (!file_.suite.empty() && task.Suite() != file_.suite)
    throw Error("policy " + name_ + " was trained on suite '" + file_.suite + "', not on " + task.Suite() +
                "'s task " + task.Name());
  seed_ = seed;
  inferences_ = 0;
  chunk_pos_ = 0;
  chunks_.resize(0, 0);
  instruction_.clear();
}

void LearnedPolicy::Infer(const sim::Observation& obs) {
  const ModelConfig& mc = file_.model;
  const int S = mc.image_size;
  if (static_cast<int>(obs.images.size()) < mc.cameras)
    throw Error("policy " + name_ + ": the observation has " + std::to_string(obs.images.size()) +
                " camera images, it needs " + std::to_string(mc.cameras));
  in_.images.resize(mc.cameras);
  for (int c = 0; c < mc.cameras; ++c) {
    const sim::Image& im = obs.images[c];
    if (im.width != S || im.height != S)
      throw Error("policy " + name_ + ": camera image " + std::to_string(c) + " is " + std::to_string(im.width) +
                  " x " + std::to_string(im.height) + ", the policy was trained on " + std::to_string(S) + " x " +
                  std::to_string(S));
    in_.images[c].resize(int64_t(S) * S * 3, 1);
    ImageToInput(im.rgb.data(), S, in_.images[c].data());
  }
  const std::array<float, sim::kProprioDim> pr = sim::Proprio(obs);
  FDB_CHECK(mc.proprio_dim == sim::kProprioDim);
  in_.proprio.resize(mc.proprio_dim, 1);
  for (int j = 0; j < mc.proprio_dim; ++j) in_.proprio(j, 0) = (pr[j] - file_.proprio_mean[j]) / file_.proprio_std[j];
  const std::string instruction = obs.instruction ? *obs.instruction : std::string();
  if (in_.words.empty() || instruction != instruction_) {
    instruction_ = instruction;
    in_.words = {WordIds(file_.vocab, instruction)};
  }
  const Mat& h = net_.Trunk(file_.params.data(), in_, cache_);
  const int W = mc.width;
  layers_.clear();
  if (options_.layers)
    for (int l = 1; l <= mc.trunk_layers; ++l) layers_.insert(layers_.end(), cache_.z[l].data(), cache_.z[l].data() + W);
  embedding_.assign(W, 0.f);
  if (mc.arch == "flow") {
    const nn::FlowHead& head = *net_.flow_head();
    const int N = std::max(1, options_.samples);
    Mat noise(head.chunk_size(), N);
    core::Rng rng(seed_, "learned-policy/noise", uint64_t(inferences_));
    for (int b = 0; b < N; ++b)
      for (int i = 0; i < head.chunk_size(); ++i) noise(i, b) = static_cast<float>(rng.Normal());
    head.Sample(file_.params.data(), h, noise, fcache_, chunks_, &hidden_);
    for (int i = 0; i < W; ++i) embedding_[i] = hidden_(i, 0);
    chunk_pos_ = 0;
  }
  ++inferences_;
}

bool LearnedPolicy::Replan() {
  if (file_.model.arch != "flow") return false;
  chunk_pos_ = file_.execute_steps;
  return true;
}

PolicyOutput LearnedPolicy::Act(const sim::Observation& obs) {
  const ModelConfig& mc = file_.model;
  const int A = mc.action_dim, W = mc.width;
  PolicyOutput out;
  std::vector<float> norm(A), raw(A);
  auto to_action = [&](const float* n, float* a) {
    file_.actions.Unnormalize(n, a);
    for (int j = 0; j < A; ++j) a[j] = std::clamp(a[j], -1.f, 1.f);
  };
  if (mc.arch == "openvla") {
    Infer(obs);
    const nn::CategoricalHead& head = *net_.token_head();
    nn::CategoricalHead::Decoded greedy;
    head.Decode(file_.params.data(), cache_.h, 0.f, nullptr, tcache_, &greedy);
    for (int j = 0; j < A; ++j) norm[j] = nn::Detokenize(greedy.tokens[j], mc.bins);
    to_action(norm.data(), raw.data());
    for (int t = 0; t < A; ++t)
      for (int i = 0; i < W; ++i) embedding_[i] += greedy.states(i, t) / float(A);
    out.token_prob = greedy.prob;
    out.token_entropy = greedy.entropy;
    if (options_.samples > 0) {
      const Mat hs = cache_.h.replicate(1, options_.samples);
      core::Rng rng(seed_, "learned-policy/tokens", uint64_t(inferences_));
      nn::CategoricalHead::Decoded sampled;
      head.Decode(file_.params.data(), hs, 1.f, &rng, tcache_, &sampled);
      std::vector<float> samples(size_t(options_.samples) * A);
      for (int b = 0; b < options_.samples; ++b) {
        for (int j = 0; j < A; ++j) norm[j] = nn::Detokenize(sampled.tokens[size_t(b) * A + j], mc.bins);
        to_action(norm.data(), samples.data() + size_t(b) * A);
      }
      out.samples = std::move(samples);
    }
  } else {
    const bool replan = chunks_.size() == 0 || chunk_pos_ >= file_.execute_steps;
    if (replan) {
      Infer(obs);
      if (options_.samples > 0) {
        const int H = mc.horizon;
        std::vector<float> samples(size_t(options_.samples) * H * A);
        for (int b = 0; b < options_.samples; ++b)
          for (int k = 0; k < H; ++k) to_action(chunks_.col(b).data() + k * A, samples.data() + (size_t(b) * H + k) * A);
        out.samples = std::move(samples);
      }
    }
    to_action(chunks_.col(0).data() + int64_t(chunk_pos_) * A, raw.data());
    ++chunk_pos_;
  }
  for (int j = 0; j < A; ++j) out.action[j] = raw[j];
  out.embedding = embedding_;
  if (options_.layers) out.layers = layers_;
  return out;
}

sim::Observation RecordedObservation(const core::Episode& e, int t) {
  if (!e.proprio || !e.images || e.images->shape.size() != 5)
    throw Error("episode " + std::to_string(e.id) + ": no proprioception or camera images recorded");
  FDB_CHECK(t >= 0 && t < e.length);
  sim::Observation obs;
  obs.step = t;
  obs.instruction = &e.instruction;
  const auto& p = *e.proprio;
  obs.ee_pos = {p(t, 0), p(t, 1), p(t, 2)};
  const Eigen::Vector3d c0(p(t, 3), p(t, 4), p(t, 5)), c1(p(t, 6), p(t, 7), p(t, 8));
  obs.ee_rot << c0, c1, c0.cross(c1);
  obs.gripper_opening = p(t, 9);
  const int cameras = int(e.images->shape[1]), size = int(e.images->shape[2]);
  const size_t n = size_t(size) * size * 3;
  for (int v = 0; v < cameras; ++v) {
    sim::Image im;
    im.width = im.height = size;
    const uint8_t* src = e.images->data.data() + (size_t(t) * cameras + v) * n;
    im.rgb.assign(src, src + n);
    obs.images.push_back(std::move(im));
  }
  return obs;
}

}  // namespace fdb::policies::learned
