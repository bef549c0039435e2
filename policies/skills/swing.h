// Swinging a hinged door shut with the closed gripper (Skill::kClose with a pivot site): rise
// clear of the door, come down beside its outer face at the target site, then follow the
// door's arc about the pivot, a little ahead of the door and slowing near the end, until the
// joint has passed joint_goal for a few steps; back off and up. The pusher stays at the
// target site's height, high on the door, so that only the fingers reach below its top edge.
#pragma once

#include "policies/skills/skill.h"

namespace fdb::policies {

class SwingSkill final : public SkillController {
 public:
  enum Phase { kRise, kAbove, kDown, kSwing, kBack, kUp, kDone };
  void Start(const sim::Subgoal& goal, const SkillContext& context) override;
  sim::Action Act(const sim::Observation& obs) override;
  bool Done() const override { return phase_ == kDone; }
  int Phase() const override { return phase_; }
  int NumPhases() const override { return kDone + 1; }
  const char* PhaseName() const override;

 private:
  void Advance(enum Phase next) {
    phase_ = next;
    steps_ = 0;
  }
  sim::Subgoal goal_;
  SkillContext ctx_;
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  bool have_sign_ = false;
  double sign_ = 1.0;  // +1 when the joint must rise past joint_goal
  int pressed_ = 0;    // steps pressed past joint_goal
  enum Phase phase_ = kRise;
  int steps_ = 0;
};

}  // namespace fdb::policies
