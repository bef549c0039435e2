// The Policy interface (DESIGN.md, Policy): Reset(task, seed), then Act(observation) once per
// control step, returning the action and what a VLA exposes to a monitor.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/controller.h"
#include "sim/observation.h"
#include "sim/task.h"

namespace fdb::policies {

struct PolicyOutput {
  sim::Action action{};               // [dx, dy, dz, dax, day, daz, gripper] in [-1, 1]
  std::vector<float> embedding;       // [d], the policy's internal embedding at this step
  std::optional<std::vector<float>> layers;         // [L * d], when the policy exposes layers
  std::optional<std::vector<float>> samples;        // [N * H * A], at inference steps only
  std::optional<std::vector<float>> token_prob;     // [K], autoregressive policies
  std::optional<std::vector<float>> token_entropy;  // [K]
};

struct PolicyConfig {
  int embed_dim = 64;   // learned policies: 0 or their weights' width
  bool layers = false;  // expose per-layer features where the policy has them (openvla)
  std::string weights;  // learned policies: a policy file instead of the shipped one
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string Name() const = 0;
  virtual int EmbedDim() const = 0;
  virtual int ActionDim() const { return 7; }
  // the shapes of the optional outputs: samples are [NumSamples(), Horizon(), ActionDim()]
  // and layers [NumLayers(), EmbedDim()] where the policy emits them
  virtual int NumSamples() const { return 0; }
  virtual int Horizon() const { return 1; }
  virtual int NumLayers() const { return 0; }
  // side in pixels of the square camera images the policy wants in Observation::images
  // (sim::ObservationCameras()); 0 = none, which spares the rollout the rendering
  virtual int ImageSize() const { return 0; }
  // multisamples per pixel of those images, as sim::MakeOsMesaRenderer takes them: -1 = the
  // scene's own (MuJoCo's 4), 0 = none. A learned policy sees what it was trained on.
  virtual int ImageSamples() const { return -1; }
  // Starts an episode of `task`; deterministic given the seed.
  virtual void Reset(const sim::Task& task, uint64_t seed) = 0;
  virtual PolicyOutput Act(const sim::Observation& obs) = 0;
  // Discards the plan the policy is executing (an action chunk, held perception), so that the
  // next Act infers anew from its observation: a cheap recovery a closed loop may order on an
  // alarm (bench/closed_loop.h). False, changing nothing, for a policy that infers at every
  // step anyway (greedy one-action policies, the scripted expert).
  virtual bool Replan() { return false; }
};

}  // namespace fdb::policies
