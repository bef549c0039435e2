// Press: close the gripper, move above the button's top site, push the fingertips a few
// millimetres into it and hold, then back away.
#pragma once

#include "policies/skills/skill.h"

namespace fdb::policies {

class PressSkill final : public SkillController {
 public:
  enum Phase { kApproach, kPush, kHold, kRetreat, kDone };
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
  enum Phase phase_ = kApproach;
  int steps_ = 0;
};

}  // namespace fdb::policies
