#include "bench/rollout.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "sim/failure.h"

namespace fdb::bench {

core::Episode RunEpisode(sim::Env& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options, int init_index) {
  const sim::Task& task = env.scene().task();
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

  bool success = false;
  int t = 0;
  while (t < max_steps) {
    const sim::Observation obs = env.Observe();
    policies::PolicyOutput out = policy.Act(obs);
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
    if (options.ctrl_log) {
      env.Step(out.action, options.ctrl_log);
    } else {
      env.Step(out.action);
    }
    tracker.Update(env.data(), t);
    ++t;
    success = env.Success();
    if (video) {
      options.renderer->Render(env.model(), env.data(), options.camera, &frame);
      options.video->Write(frame, caption(success ? "success" : "running"));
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
