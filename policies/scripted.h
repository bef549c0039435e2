// The scripted expert: runs the task's plan (sim::Task::Plan) subgoal by subgoal through the
// skill controllers of policies/skills/, driven by the true object poses. It is the
// reference competent policy and the skeleton the stochastic stand-ins perturb.
#pragma once

#include <memory>

#include "policies/embedding.h"
#include "policies/policy.h"
#include "policies/skills/skill.h"

namespace fdb::policies {

class ScriptedPolicy final : public Policy {
 public:
  explicit ScriptedPolicy(const PolicyConfig& config);
  std::string Name() const override { return "scripted"; }
  int EmbedDim() const override { return embed_dim_; }
  void Reset(const sim::Task& task, uint64_t seed) override;
  PolicyOutput Act(const sim::Observation& obs) override;

  bool done() const { return subgoal_ >= static_cast<int>(plan_.size()); }
  int subgoal() const { return subgoal_; }
  // the running skill's phase name, "done" after the plan
  std::string phase() const { return done() ? "done" : skill_->PhaseName(); }

 private:
  void StartSubgoal(const sim::Observation& obs);
  int embed_dim_;
  std::unique_ptr<EmbeddingNet> net_;
  std::vector<sim::Subgoal> plan_;
  Eigen::VectorXf instruction_;
  SkillContext context_;
  bool started_ = false;
  int subgoal_ = 0;
  std::unique_ptr<SkillController> skill_;
  Eigen::VectorXf features_;
};

}  // namespace fdb::policies
