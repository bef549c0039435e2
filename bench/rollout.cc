#include "bench/rollout.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>

#include "core/error.h"
#include "core/random.h"
#include "sim/failure.h"

namespace fdb::bench {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// checks the options before the env is touched, then resets it; returns the episode's variant
int ResetFor(sim::Environment& env, const policies::Policy& policy, const RolloutOptions& options, uint64_t seed,
             int init_index) {
  const int image_size = policy.ImageSize();
  if (image_size < 0 || image_size > kMaxImageSize) {
    throw Error("policy " + policy.Name() + ": ImageSize() " + std::to_string(image_size) +
                " is outside [0, " + std::to_string(kMaxImageSize) + "]");
  }
  if (options.action_noise < 0 || !std::isfinite(options.action_noise)) {
    throw Error("rollout: action noise must be finite and >= 0, got " +
                std::to_string(options.action_noise));
  }
  env.Reset(seed, init_index);
  return env.variant();
}

}  // namespace

// what the stepper records, appended as it comes
struct EpisodeStepper::Buffers {
  int image_size = 0;
  std::unique_ptr<sim::Renderer> own_renderer;
  sim::Renderer* camera_renderer = nullptr;
  std::vector<sim::Image> images;
  std::vector<uint8_t> pixels;  // [t, V, S, S, 3]
  size_t frame_bytes = 0;
  std::optional<core::Rng> noise;
  int d = 0, a_dim = 0, sample_size = 0;
  core::MatrixF embeddings, actions, proprio;
  std::vector<float> layers, samples, token_prob, token_entropy;
  std::vector<int32_t> inference_steps;
  int num_layers = 0, tokens = 0;
  bool any_samples = false, any_layers = false, any_tokens = false;
  sim::Image frame;
  bool video = false;
  RolloutTimes times;
};

EpisodeStepper::EpisodeStepper(sim::Environment& env, policies::Policy& policy, int episode_id, uint64_t seed,
                               const RolloutOptions& options, int init_index)
    : env_(env),
      policy_(policy),
      options_(options),
      variant_(ResetFor(env, policy, options, seed, init_index)),
      task_(env.task(), variant_),
      tracker_(env.failure_view(), task_.Plan()),
      b_(std::make_unique<Buffers>()),
      episode_id_(episode_id),
      seed_(seed),
      max_steps_(env.task().MaxSteps()) {
  Buffers& b = *b_;
  b.image_size = policy.ImageSize();
  // the observation cameras' renderer: the caller's, or one for this episode
  if (b.image_size > 0) {
    b.camera_renderer = options.camera_renderer;
    if (b.camera_renderer == nullptr) {
      b.own_renderer = MakeCameraRenderer(env, policy);
      b.camera_renderer = b.own_renderer.get();
    }
    // the policy sees the images it was trained on: a caller's renderer of another
    // multisample count would shift every pixel's edge and the policy with it
    if (const int want = sim::EffectiveSamples(env.RenderModel(), policy.ImageSamples());
        b.camera_renderer->Samples() != want) {
      throw Error("rollout: the camera renderer multisamples " + std::to_string(b.camera_renderer->Samples()) +
                  " times, but policy " + policy.Name() + " was trained on images of " + std::to_string(want));
    }
    b.images.resize(sim::ObservationCameras().size());
  }
  b.frame_bytes = static_cast<size_t>(b.image_size) * b.image_size * 3;
  if (options.action_noise > 0) b.noise.emplace(options.noise_key);
  // the policy sees the episode's variant: its instruction and plan
  policy.Reset(task_, seed);
  // the simulator's own watch for the first irreversible failure event (sim/failure.h)
  tracker_.Start(env.failure_view());
  b.d = policy.EmbedDim();
  b.a_dim = policy.ActionDim();
  b.embeddings.resize(max_steps_, b.d);
  b.actions.resize(max_steps_, b.a_dim);
  b.proprio.resize(max_steps_, sim::kProprioDim);
  b.sample_size = policy.NumSamples() * policy.Horizon() * b.a_dim;
  b.video = options.video != nullptr && options.renderer != nullptr;
}

EpisodeStepper::~EpisodeStepper() = default;

const policies::PolicyOutput& EpisodeStepper::Act() {
  FDB_CHECK(!done() && !acted_);
  Buffers& b = *b_;
  const int t = t_, d = b.d, a_dim = b.a_dim;
  const std::vector<std::string>& cameras = sim::ObservationCameras();
  sim::Observation obs = env_.Observe();
  const std::array<float, sim::kProprioDim> p = sim::Proprio(obs);
  std::memcpy(b.proprio.row(t).data(), p.data(), sizeof(float) * sim::kProprioDim);
  if (b.image_size > 0) {
    const Clock::time_point t_render = Clock::now();
    for (size_t v = 0; v < b.images.size(); ++v) {
      b.camera_renderer->Render(env_.RenderModel(), env_.RenderData(), cameras[v], &b.images[v]);
      if (b.images[v].width != b.image_size || b.images[v].height != b.image_size ||
          b.images[v].rgb.size() != b.frame_bytes) {
        throw Error("rollout: the camera renderer gave a " + std::to_string(b.images[v].width) + "x" +
                    std::to_string(b.images[v].height) + " image of '" + cameras[v] + "' but policy " +
                    policy_.Name() + " asks for " + std::to_string(b.image_size) + "x" + std::to_string(b.image_size));
      }
      if (options_.record_images) b.pixels.insert(b.pixels.end(), b.images[v].rgb.begin(), b.images[v].rgb.end());
    }
    b.times.cameras += Since(t_render);
    obs.images.swap(b.images);  // lent to the policy for this step, no copy
  }
  const Clock::time_point t_policy = Clock::now();
  out_ = policy_.Act(obs);
  b.times.policy += Since(t_policy);
  if (b.image_size > 0) obs.images.swap(b.images);
  const policies::PolicyOutput& out = out_;
  FDB_CHECK(static_cast<int>(out.embedding.size()) == d);
  std::memcpy(b.embeddings.row(t).data(), out.embedding.data(), sizeof(float) * d);
  for (int i = 0; i < a_dim; ++i) b.actions(t, i) = static_cast<float>(out.action[i]);
  if (out.layers) {
    if (t == 0) b.num_layers = static_cast<int>(out.layers->size()) / d;
    FDB_CHECK(t == 0 || b.any_layers);
    FDB_CHECK(b.num_layers > 0 && static_cast<int>(out.layers->size()) == b.num_layers * d);
    b.any_layers = true;
    b.layers.insert(b.layers.end(), out.layers->begin(), out.layers->end());
  } else {
    FDB_CHECK(!b.any_layers);
  }
  if (out.samples) {
    FDB_CHECK(b.sample_size > 0 && static_cast<int>(out.samples->size()) == b.sample_size);
    b.any_samples = true;
    b.samples.insert(b.samples.end(), out.samples->begin(), out.samples->end());
    b.inference_steps.push_back(t);
  }
  if (out.token_prob && out.token_entropy) {
    if (t == 0) b.tokens = static_cast<int>(out.token_prob->size());
    FDB_CHECK(t == 0 || b.any_tokens);
    FDB_CHECK(b.tokens > 0 && static_cast<int>(out.token_prob->size()) == b.tokens &&
              static_cast<int>(out.token_entropy->size()) == b.tokens);
    b.any_tokens = true;
    b.token_prob.insert(b.token_prob.end(), out.token_prob->begin(), out.token_prob->end());
    b.token_entropy.insert(b.token_entropy.end(), out.token_entropy->begin(), out.token_entropy->end());
  } else {
    FDB_CHECK(!b.any_tokens);
  }
  acted_ = true;
  return out_;
}

void EpisodeStepper::Execute() {
  FDB_CHECK(acted_);
  Buffers& b = *b_;
  // the executed action: the policy's, or with DART noise on the pose dimensions
  sim::Action executed = out_.action;
  if (b.noise && t_ >= options_.noise_from_step) {
    for (int i = 0; i < 6; ++i) {
      executed[i] = std::clamp(executed[i] + options_.action_noise * b.noise->Normal(), -1.0, 1.0);
    }
  }
  if (options_.executed_log) options_.executed_log->push_back(executed);
  const Clock::time_point t_physics = Clock::now();
  if (options_.ctrl_log) {
    auto* mujoco = dynamic_cast<sim::Env*>(&env_);
    if (!mujoco) throw Error("rollout: a ctrl log is recorded on MuJoCo only, not on " + env_.Engine());
    mujoco->Step(executed, options_.ctrl_log);
  } else {
    env_.Step(executed);
  }
  tracker_.Update(env_.failure_view(), t_);
  ++t_;
  success_ = env_.Success();
  b.times.physics += Since(t_physics);
  if (b.video) {
    const Clock::time_point t_video = Clock::now();
    options_.renderer->Render(env_.RenderModel(), env_.RenderData(), options_.camera, &b.frame);
    options_.video->Write(b.frame, "t=" + std::to_string(env_.step()) + " " + task_.Name() + " " +
                                       (success_ ? "success" : "running"));
    b.times.video += Since(t_video);
  }
  acted_ = false;
}

core::Episode EpisodeStepper::Finish() {
  Buffers& b = *b_;
  const int t = t_;
  if (b.video && !success_) {
    // hold the last frame briefly with the outcome so viewers see how it ended
    for (int i = 0; i < 10; ++i)
      options_.video->Write(b.frame, "t=" + std::to_string(env_.step()) + " " + task_.Name() + " failure");
  }
  core::Episode e;
  e.id = episode_id_;
  e.task = env_.task().Id();
  e.seed = seed_;
  e.success = success_;
  e.length = t;
  e.embeddings = b.embeddings.topRows(t);
  e.actions = b.actions.topRows(t);
  e.proprio = b.proprio.topRows(t);
  e.instruction = env_.instruction();
  b.times.steps = t;
  if (options_.times) options_.times->Add(b.times);
  if (b.image_size > 0 && options_.record_images) {
    const int64_t views = static_cast<int64_t>(sim::ObservationCameras().size());
    e.images = core::ImagesU8{{t, views, b.image_size, b.image_size, 3}, std::move(b.pixels)};
  }
  if (std::optional<sim::FailureEvent> onset = tracker_.Onset(success_, t)) {
    e.onset_step = onset->step;
    e.failure_type = onset->type;
  }
  if (b.any_layers) e.layers = core::TensorF{{t, b.num_layers, b.d}, std::move(b.layers)};
  if (b.any_samples) {
    const int64_t m = static_cast<int64_t>(b.inference_steps.size());
    e.samples = core::TensorF{{m, policy_.NumSamples(), policy_.Horizon(), b.a_dim}, std::move(b.samples)};
    e.inference_steps = std::move(b.inference_steps);
  }
  if (b.any_tokens) {
    e.token_prob = Eigen::Map<core::MatrixF>(b.token_prob.data(), t, b.tokens);
    e.token_entropy = Eigen::Map<core::MatrixF>(b.token_entropy.data(), t, b.tokens);
  }
  return e;
}

std::unique_ptr<sim::Renderer> MakeCameraRenderer(const sim::Environment& env, const policies::Policy& policy) {
  const int size = policy.ImageSize();
  if (size <= 0) return nullptr;
  return sim::MakeOsMesaRenderer(env.RenderModel(), size, size, policy.ImageSamples());
}

sim::Renderer* WorkerCameraRenderer(std::map<int, std::unique_ptr<sim::Renderer>>& renderers,
                                    const sim::Environment& env, const policies::Policy& policy) {
  if (policy.ImageSize() <= 0) return nullptr;
  auto& r = renderers[env.task().Id()];
  if (!r) r = MakeCameraRenderer(env, policy);
  return r.get();
}

core::Episode RunEpisode(sim::Environment& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options, int init_index) {
  EpisodeStepper stepper(env, policy, episode_id, seed, options, init_index);
  while (!stepper.done()) {
    stepper.Act();
    stepper.Execute();
  }
  return stepper.Finish();
}

}  // namespace fdb::bench
