// A behaviour-cloned policy as a policies::Policy: it sees only what a VLA sees (the two camera
// images, proprioception and the instruction) and exposes what a VLA exposes to a monitor.
// - arch "openvla": one action per step from the greedy 7-token decode; the chosen tokens'
//   probabilities and entropies; N actions sampled at temperature 1; the embedding is the
//   head's hidden state averaged over the 7 token predictions (SAFE's OpenVLA feature).
// - arch "flow": a chunk of H actions per inference from N noise seeds (the first executed),
//   replanning every execute_steps; the embedding is the velocity network's last hidden state
//   of the executed chunk at the final Euler step, held for the executed steps.
// With layers, every trunk layer's state z_1..z_L (at the inference step) is exposed too.
#pragma once

#include <memory>
#include <string>

#include "core/episode.h"
#include "policies/learned/model.h"
#include "policies/learned/policy_file.h"
#include "policies/policy.h"

namespace fdb::policies::learned {

struct LearnedPolicyOptions {
  int samples = 10;     // N sampled actions or chunks per inference (0 = none)
  bool layers = false;  // expose the trunk's layers
};

class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy(std::string name, PolicyFile file, LearnedPolicyOptions options = {});
  // loads a policy file (throws fdb::Error naming it); expect_arch as LoadPolicy
  static std::unique_ptr<LearnedPolicy> FromFile(const std::string& name, const std::string& path,
                                                 LearnedPolicyOptions options = {},
                                                 const std::string& expect_arch = "");
  std::string Name() const override { return name_; }
  int EmbedDim() const override { return file_.model.width; }
  int ActionDim() const override { return file_.model.action_dim; }
  int NumSamples() const override { return options_.samples; }
  int Horizon() const override { return file_.model.arch == "flow" ? file_.model.horizon : 1; }
  int NumLayers() const override { return options_.layers ? file_.model.trunk_layers : 0; }
  int ImageSize() const override { return file_.model.image_size; }
  int ImageSamples() const override { return file_.model.image_samples; }
  void Reset(const sim::Task& task, uint64_t seed) override;
  PolicyOutput Act(const sim::Observation& obs) override;
  // flow: the executed chunk is dropped and the next Act infers a new one (its noise drawn
  // from the next inference's stream); openvla decodes every step: false
  bool Replan() override;
  const PolicyFile& file() const { return file_; }
  // content hash of the weights (core::HashHex of the float32 parameters)
  std::string WeightsHash() const;

 private:
  void Infer(const sim::Observation& obs);
  std::string name_;
  PolicyFile file_;
  LearnedPolicyOptions options_;
  VlaNet net_;
  uint64_t seed_ = 0;
  int64_t inferences_ = 0;
  std::string instruction_;
  Inputs in_;
  VlaNet::Cache cache_;
  nn::CategoricalHead::Cache tcache_;
  nn::FlowHead::Cache fcache_;
  // the current plan: normalised chunk (flow) and what this inference exposes
  nn::Mat chunks_, hidden_;
  int chunk_pos_ = 0;
  std::vector<float> embedding_, layers_;
};

// The observation a recorded step gave a policy that sees what a VLA sees: the step's
// proprioception (sim::Proprio's inverse; the rotation's third column is the cross product of
// the first two), its camera images (core::Episode::images, every camera) and the episode's
// instruction (pointing into `e`). fdb::Error when the episode has no proprioception or images.
sim::Observation RecordedObservation(const core::Episode& e, int t);

}  // namespace fdb::policies::learned
