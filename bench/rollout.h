// One rollout: a policy drives an environment until the task succeeds or the step cap, and
// everything a monitor needs is recorded into a core::Episode.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/episode.h"
#include "policies/policy.h"
#include "sim/env.h"
#include "sim/environment.h"
#include "sim/failure.h"
#include "sim/render.h"
#include "sim/video.h"

namespace fdb::bench {

// Wall seconds of an episode's parts, accumulated over the episodes it is passed to.
struct RolloutTimes {
  double physics = 0;  // Env::Step, the failure tracker and the success predicate
  double cameras = 0;  // the policy's camera images (off-screen rendering)
  double policy = 0;   // Policy::Act (the network, for learned policies)
  double video = 0;    // rendering and encoding the episode's video
  int64_t steps = 0;
  void Add(const RolloutTimes& o) {
    physics += o.physics, cameras += o.cameras, policy += o.policy, video += o.video, steps += o.steps;
  }
};

struct RolloutOptions {
  sim::Renderer* renderer = nullptr;   // with video: renders the camera below every step
  sim::VideoWriter* video = nullptr;
  std::string camera = "agentview";
  std::vector<double>* ctrl_log = nullptr;  // benchmarks: every substep's ctrl, appended
  // Observation images for a policy with ImageSize() > 0: rendered from every camera of
  // sim::ObservationCameras() before every Act by this renderer (whose size and multisample
  // count must be the policy's: Policy::ImageSize, ImageSamples), or, when null, by one that
  // RunEpisode creates for the episode. Renderer
  // contexts belong to one thread: give each worker its own.
  sim::Renderer* camera_renderer = nullptr;
  // DART-style noise injection (demonstrations): the executed action is the policy's action
  // plus N(0, action_noise^2) on the 6 pose dimensions, clipped to [-1, 1], the gripper
  // untouched, drawn from core::Rng(noise_key); the recorded action stays the policy's own.
  double action_noise = 0.0;
  uint64_t noise_key = 0;
  // the first control step the noise applies to (hand-off demonstrations: from the expert's
  // first step); the stream's first draw goes to this step
  int noise_from_step = 0;
  std::vector<sim::Action>* executed_log = nullptr;  // tests: every executed action, appended
  // keep the rendered camera images in the episode (demonstrations); the policy sees them
  // either way
  bool record_images = true;
  RolloutTimes* times = nullptr;  // accumulates the episode's per-part wall time when set
};

// The largest Policy::ImageSize() RunEpisode renders (fdb::Error above it).
inline constexpr int kMaxImageSize = 128;

// One episode, a control step at a time (what RunEpisode loops over, and what a closed loop
// drives): Act() asks the policy for the current observation's action and records what it
// exposes; Execute() steps the simulator with it (or with an outside action). The env, the
// policy and the options' renderers must outlive the stepper.
class EpisodeStepper {
 public:
  // Resets the env (seed, stored initial state init_index) and the policy.
  EpisodeStepper(sim::Environment& env, policies::Policy& policy, int episode_id, uint64_t seed,
                 const RolloutOptions& options = {}, int init_index = -1);
  ~EpisodeStepper();
  EpisodeStepper(const EpisodeStepper&) = delete;
  EpisodeStepper& operator=(const EpisodeStepper&) = delete;

  bool done() const { return success_ || t_ >= max_steps_; }
  bool success() const { return success_; }
  int step() const { return t_; }  // control steps executed
  // the policy's output at the current step (recorded into the episode)
  const policies::PolicyOutput& Act();
  // executes the last Act()'s action (with the options' noise), then the tracker, the success
  // predicate and the video frame
  void Execute();
  const sim::FailureTracker& tracker() const { return tracker_; }
  const sim::VariantTask& task() const { return task_; }
  // the recorded episode of the steps so far (call once, at the end)
  core::Episode Finish();

 private:
  struct Buffers;
  sim::Environment& env_;
  policies::Policy& policy_;
  RolloutOptions options_;
  int variant_;  // initialised by resetting the env, before task_ (declaration order)
  sim::VariantTask task_;
  sim::FailureTracker tracker_;
  std::unique_ptr<Buffers> b_;
  int episode_id_;
  uint64_t seed_;
  int max_steps_;
  int t_ = 0;
  bool success_ = false;
  bool acted_ = false;
  policies::PolicyOutput out_;
};

// Runs one episode from (seed), starting from the task's stored initial state `init_index`
// (sim::Env::Reset), and returns it with id / task filled from the arguments. The episode
// always carries the proprioception of every step (sim::Proprio) and the episode's
// instruction; images [T, V, S, S, 3] when the policy asks for S = ImageSize() > 0 and
// options.record_images.
core::Episode RunEpisode(sim::Environment& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options = {}, int init_index = -1);

// A renderer of the policy's observation cameras for env's scene (the policy's ImageSize and
// ImageSamples), or null for a policy that sees no images.
std::unique_ptr<sim::Renderer> MakeCameraRenderer(const sim::Environment& env, const policies::Policy& policy);
// A worker's camera renderer for env's task, made on first use and kept in `renderers` (by task
// id) for the worker's later episodes and their replays; null for a policy that sees no images.
sim::Renderer* WorkerCameraRenderer(std::map<int, std::unique_ptr<sim::Renderer>>& renderers,
                                    const sim::Environment& env, const policies::Policy& policy);

}  // namespace fdb::bench
