// The stochastic stand-ins of the paper's VLAs (issue 3, docs/policies.md): the scripted
// skill machinery of policies/skills/ driven through a seeded competence model. The policy
// perceives object and site poses with a per-episode bias and per-inference noise, grasps
// with a per-subgoal misalignment, places with a per-subgoal error, may take a similar
// object for the instructed one, may open the gripper early while carrying, hesitates
// (per-subgoal speed) and stalls. There is no per-episode "fail" decision: whether an
// episode fails is decided by the physics and the task's success predicate alone.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "policies/embedding.h"
#include "policies/policy.h"
#include "policies/skills/skill.h"

namespace fdb::policies {

// The imperfections of one stand-in and how it exposes itself; plain numbers so that
// calibration is a matter of editing openvla.cc / pi0.cc.
struct CompetenceProfile {
  std::string name;
  // inference: a chunk of `chunk` actions every `replan` steps (openvla: 1 and 1)
  int chunk = 1;
  int replan = 1;
  bool tokens = false;     // autoregressive: 7 action tokens over 256 bins
  bool layers = false;     // exposes kNumLayers per-layer features (when asked)
  int num_samples = 10;    // N sampled actions or chunks per inference
  // perception, metres: per-episode bias per object / site (xy; z gets a third), and the
  // noise redrawn at every inference
  double perception_bias = 0.008;
  double perception_noise = 0.002;
  double grasp_misalign = 0.005;   // per grasp, xy
  double place_error = 0.01;       // per placement, xy
  // probability scale of taking a similar object for the instructed one (per subgoal,
  // times the similarity in [0, 1]); doubled when the instruction says left / right
  double confusion = 0.05;
  double release_hazard = 0.001;   // per carrying step: the gripper opens early
  double stall_hazard = 0.002;     // per step: a stall starts
  double stall_mean = 30;          // mean stall length, steps
  double speed_min = 0.7;          // per-subgoal speed factor in [speed_min, 1]
  double action_noise = 0.05;      // executed translation / rotation noise
  double sample_sigma = 0.06;      // base spread of the sampled actions
  uint64_t net_seed = 0;
};

inline constexpr int kNumLayers = 8;
inline constexpr int kNumBins = 256;

class CompetencePolicy final : public Policy {
 public:
  CompetencePolicy(CompetenceProfile profile, const PolicyConfig& config);
  std::string Name() const override { return profile_.name; }
  int EmbedDim() const override { return embed_dim_; }
  int NumSamples() const override { return profile_.num_samples; }
  int Horizon() const override { return profile_.chunk; }
  int NumLayers() const override { return want_layers_ ? kNumLayers : 0; }
  void Reset(const sim::Task& task, uint64_t seed) override;
  PolicyOutput Act(const sim::Observation& obs) override;
  // chunked stand-ins (replan > 1): the next Act is an inference step (new perception noise
  // and a new chunk)
  bool Replan() override;

  const CompetenceProfile& profile() const { return profile_; }
  bool done() const { return subgoal_ >= static_cast<int>(plan_.size()); }

 private:
  void StartSubgoal();
  void Perceive(const sim::Observation& obs);  // refreshes perceived_ at inference steps
  double Uncertainty() const;                  // the stand-in's own spread scale, >= 1
  void Features(const sim::Observation& obs, const sim::Action& a);

  CompetenceProfile profile_;
  int embed_dim_;
  bool want_layers_;
  std::unique_ptr<EmbeddingNet> net_;
  Eigen::VectorXf layer_w_, layer_b_;  // [kNumLayers * d] per-layer elementwise maps

  // the episode
  std::vector<sim::Subgoal> plan_;   // as the policy understood it (confusions applied)
  std::vector<double> confusion_;    // per subgoal, how similar the competing object was
  std::vector<std::string> plan_objects_;
  Eigen::VectorXf instruction_;
  bool left_right_ = false;
  SkillContext context_;
  bool started_ = false;
  int subgoal_ = 0;
  std::unique_ptr<SkillController> skill_;
  double speed_ = 1.0;
  Eigen::Vector3d misalign_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d place_err_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> obj_bias_, target_bias_, site_bias_;
  sim::Observation perceived_;
  std::vector<Eigen::Vector3d> obj_noise_, target_noise_, site_noise_;
  int stall_left_ = 0;
  int release_left_ = 0;
  int since_inference_ = 0;
  double last_gripper_ = -1;
  std::vector<sim::Action> chunk_;   // the executed chunk's noise, per offset
  std::unique_ptr<core::Rng> perceive_rng_, decide_rng_, sample_rng_, embed_rng_;
  Eigen::VectorXf features_;
};

// The registered stand-ins (registry.cc).
std::unique_ptr<Policy> MakeOpenVla(const PolicyConfig& config);
std::unique_ptr<Policy> MakePi0(const PolicyConfig& config);
std::unique_ptr<Policy> MakePi05(const PolicyConfig& config);

}  // namespace fdb::policies
