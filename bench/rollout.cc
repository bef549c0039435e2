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

core::Episode RunEpisode(sim::Env& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options, int init_index) {
  const sim::Task& task = env.scene().task();
  const int image_size = policy.ImageSize();
  if (image_size < 0 || image_size > kMaxImageSize) {
    throw Error("policy " + policy.Name() + ": ImageSize() " + std::to_string(image_size) +
                " is outside [0, " + std::to_string(kMaxImageSize) + "]");
  }
  if (options.action_noise < 0 || !std::isfinite(options.action_noise)) {
    throw Error("rollout: action noise must be finite and >= 0, got " +
                std::to_string(options.action_noise));
  }
  // the observation cameras' renderer: the caller's, or one for this episode
  std::unique_ptr<sim::Renderer> own_renderer;
  sim::Renderer* camera_renderer = nullptr;
  if (image_size > 0) {
    camera_renderer = options.camera_renderer;
    if (camera_renderer == nullptr) {
      own_renderer = sim::MakeOsMesaRenderer(env.model(), image_size, image_size);
      camera_renderer = own_renderer.get();
    }
  }
  const std::vector<std::string>& cameras = sim::ObservationCameras();
  const int64_t views = static_cast<int64_t>(cameras.size());
  const size_t frame_bytes = static_cast<size_t>(image_size) * image_size * 3;
  std::vector<sim::Image> images(image_size > 0 ? cameras.size() : 0);
  std::vector<uint8_t> pixels;  // [t, V, S, S, 3], appended
  std::optional<core::Rng> noise;
  if (options.action_noise > 0) noise.emplace(options.noise_key);

  env.Reset(seed, init_index);
  // the policy sees the episode's variant: its instruction and plan
  const sim::VariantTask episode_task(task, env.variant());
  policy.Reset(episode_task, seed);
  // the simulator's own watch for the first irreversible failure event (sim/failure.h)
  sim::FailureTracker tracker(env.scene(), episode_task.Plan());
  tracker.Start(env.data());
  const int max_steps = task.MaxSteps();
  const int d = policy.EmbedDim(), a_dim = policy.ActionDim();
  core::MatrixF embeddings(max_steps, d), actions(max_steps, a_dim);
  core::MatrixF proprio(max_steps, sim::kProprioDim);
  // optional outputs, appended as they come
  std::vector<float> layers, samples, token_prob, token_entropy;
  std::vector<int32_t> inference_steps;
  int num_layers = 0, tokens = 0;
  const int sample_size = policy.NumSamples() * policy.Horizon() * a_dim;
  bool any_samples = false, any_layers = false, any_tokens = false;
  sim::Image frame;
  const bool video = options.video != nullptr && options.renderer != nullptr;
  auto caption = [&](const char* status) {
    return "t=" + std::to_string(env.step()) + " " + task.Name() + " " + status;
  };

  using Clock = std::chrono::steady_clock;
  RolloutTimes times;
  auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  const bool keep_images = options.record_images;
  bool success = false;
  int t = 0;
  while (t < max_steps) {
    sim::Observation obs = env.Observe();
    const std::array<float, sim::kProprioDim> p = sim::Proprio(obs);
    std::memcpy(proprio.row(t).data(), p.data(), sizeof(float) * sim::kProprioDim);
    if (image_size > 0) {
      const Clock::time_point t_render = Clock::now();
      for (size_t v = 0; v < images.size(); ++v) {
        camera_renderer->Render(env.model(), env.data(), cameras[v], &images[v]);
        if (images[v].width != image_size || images[v].height != image_size ||
            images[v].rgb.size() != frame_bytes) {
          throw Error("rollout: the camera renderer gave a " + std::to_string(images[v].width) +
                      "x" + std::to_string(images[v].height) + " image of '" + cameras[v] +
                      "' but policy " + policy.Name() + " asks for " +
                      std::to_string(image_size) + "x" + std::to_string(image_size));
        }
        if (keep_images) pixels.insert(pixels.end(), images[v].rgb.begin(), images[v].rgb.end());
      }
      times.cameras += since(t_render);
      obs.images.swap(images);  // lent to the policy for this step, no copy
    }
    const Clock::time_point t_policy = Clock::now();
    policies::PolicyOutput out = policy.Act(obs);
    times.policy += since(t_policy);
    if (image_size > 0) obs.images.swap(images);
    FDB_CHECK(static_cast<int>(out.embedding.size()) == d);
    std::memcpy(embeddings.row(t).data(), out.embedding.data(), sizeof(float) * d);
    for (int i = 0; i < a_dim; ++i) actions(t, i) = static_cast<float>(out.action[i]);
    if (out.layers) {
      if (t == 0) num_layers = static_cast<int>(out.layers->size()) / d;
      FDB_CHECK(t == 0 || any_layers);
      FDB_CHECK(num_layers > 0 && static_cast<int>(out.layers->size()) == num_layers * d);
      any_layers = true;
      layers.insert(layers.end(), out.layers->begin(), out.layers->end());
    } else {
      FDB_CHECK(!any_layers);
    }
    if (out.samples) {
      FDB_CHECK(sample_size > 0 && static_cast<int>(out.samples->size()) == sample_size);
      any_samples = true;
      samples.insert(samples.end(), out.samples->begin(), out.samples->end());
      inference_steps.push_back(t);
    }
    if (out.token_prob && out.token_entropy) {
      if (t == 0) tokens = static_cast<int>(out.token_prob->size());
      FDB_CHECK(t == 0 || any_tokens);
      FDB_CHECK(tokens > 0 && static_cast<int>(out.token_prob->size()) == tokens &&
                static_cast<int>(out.token_entropy->size()) == tokens);
      any_tokens = true;
      token_prob.insert(token_prob.end(), out.token_prob->begin(), out.token_prob->end());
      token_entropy.insert(token_entropy.end(), out.token_entropy->begin(),
                           out.token_entropy->end());
    } else {
      FDB_CHECK(!any_tokens);
    }
    // the executed action: the policy's, or with DART noise on the pose dimensions
    sim::Action executed = out.action;
    if (noise) {
      for (int i = 0; i < 6; ++i) {
        executed[i] = std::clamp(executed[i] + options.action_noise * noise->Normal(), -1.0, 1.0);
      }
    }
    if (options.executed_log) options.executed_log->push_back(executed);
    const Clock::time_point t_physics = Clock::now();
    if (options.ctrl_log) {
      env.Step(executed, options.ctrl_log);
    } else {
      env.Step(executed);
    }
    tracker.Update(env.data(), t);
    ++t;
    success = env.Success();
    times.physics += since(t_physics);
    if (video) {
      const Clock::time_point t_video = Clock::now();
      options.renderer->Render(env.model(), env.data(), options.camera, &frame);
      options.video->Write(frame, caption(success ? "success" : "running"));
      times.video += since(t_video);
    }
    if (success) break;
  }
  if (video && !success) {
    // hold the last frame briefly with the outcome so viewers see how it ended
    for (int i = 0; i < 10; ++i) options.video->Write(frame, caption("failure"));
  }

  core::Episode e;
  e.id = episode_id;
  e.task = task.Id();
  e.seed = seed;
  e.success = success;
  e.length = t;
  e.embeddings = embeddings.topRows(t);
  e.actions = actions.topRows(t);
  e.proprio = proprio.topRows(t);
  e.instruction = env.instruction();
  times.steps = t;
  if (options.times) options.times->Add(times);
  if (image_size > 0 && keep_images) {
    e.images = core::ImagesU8{{t, views, image_size, image_size, 3}, std::move(pixels)};
  }
  if (std::optional<sim::FailureEvent> onset = tracker.Onset(success, t)) {
    e.onset_step = onset->step;
    e.failure_type = onset->type;
  }
  if (any_layers) e.layers = core::TensorF{{t, num_layers, d}, std::move(layers)};
  if (any_samples) {
    const int64_t m = static_cast<int64_t>(inference_steps.size());
    e.samples = core::TensorF{{m, policy.NumSamples(), policy.Horizon(), a_dim}, std::move(samples)};
    e.inference_steps = std::move(inference_steps);
  }
  if (any_tokens) {
    e.token_prob = Eigen::Map<core::MatrixF>(token_prob.data(), t, tokens);
    e.token_entropy = Eigen::Map<core::MatrixF>(token_entropy.data(), t, tokens);
  }
  return e;
}

}  // namespace fdb::bench
