// Pushing an articulated fixture with the closed gripper: the knob lever of a stove
// (Skill::kTurnOn) or a drawer's front panel (Skill::kClose). The subgoal names the point to
// push (target site), the displacement to push it by (place_offset), the fixture joint and
// the value past which it is done (joint, joint_goal).
#pragma once

#include "policies/skills/skill.h"

namespace fdb::policies {

class PushSkill final : public SkillController {
 public:
  enum Phase { kAbove, kDown, kPush, kBack, kUp, kDone };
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
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero(), push_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  bool have_start_ = false;
  double sign_ = 1.0;  // +1 when the joint must rise past joint_goal
  enum Phase phase_ = kAbove;
  int steps_ = 0;
};

}  // namespace fdb::policies
