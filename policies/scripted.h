// The scripted expert: follows the task's plan (sim::Task::Plan) with a pick-and-place skill
// driven by the true object poses: approach above the object, descend, grasp, lift, carry
// above the target, lower, release, retreat; then the next subgoal. It is the reference
// competent policy (and, in issue 3, the skeleton the stochastic stand-ins perturb).
#pragma once

#include <memory>

#include "policies/embedding.h"
#include "policies/policy.h"

namespace fdb::policies {

enum class Phase { kApproach, kDescend, kGrasp, kLift, kCarry, kLower, kRelease, kRetreat, kDone };
inline constexpr int kNumPhases = 9;
const char* PhaseName(Phase p);

class ScriptedPolicy final : public Policy {
 public:
  explicit ScriptedPolicy(const PolicyConfig& config);
  std::string Name() const override { return "scripted"; }
  int EmbedDim() const override { return embed_dim_; }
  void Reset(const sim::Task& task, uint64_t seed) override;
  PolicyOutput Act(const sim::Observation& obs) override;
  Phase phase() const { return phase_; }
  int subgoal() const { return subgoal_; }

 private:
  void Advance(Phase next);
  int embed_dim_;
  std::unique_ptr<EmbeddingNet> net_;
  std::vector<sim::Subgoal> plan_;
  Eigen::VectorXf instruction_;
  Eigen::Matrix3d home_rot_ = Eigen::Matrix3d::Identity();
  bool have_home_ = false;
  int subgoal_ = 0;
  Phase phase_ = Phase::kApproach;
  int phase_steps_ = 0;
  Eigen::Vector3d place_offset_ = Eigen::Vector3d::Zero();
  Eigen::VectorXf features_;
};

}  // namespace fdb::policies
