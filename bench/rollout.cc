#include "bench/rollout.h"

#include <cstring>

#include "core/error.h"

namespace fdb::bench {

core::Episode RunEpisode(sim::Env& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options) {
  const sim::Task& task = env.scene().task();
  env.Reset(seed);
  // the policy sees the episode's variant: its instruction and plan
  const sim::VariantTask episode_task(task, env.variant());
  policy.Reset(episode_task, seed);
  const int max_steps = task.MaxSteps();
  const int d = policy.EmbedDim(), a_dim = policy.ActionDim();
  core::MatrixF embeddings(max_steps, d), actions(max_steps, a_dim);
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
    if (options.ctrl_log) {
      env.Step(out.action, options.ctrl_log);
    } else {
      env.Step(out.action);
    }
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
  return e;
}

}  // namespace fdb::bench
