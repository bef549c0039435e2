// Pick and place: approach above the object, descend, grasp, lift, carry above the target
// region, lower, release, retreat.
#pragma once

#include "policies/skills/skill.h"

namespace fdb::policies {

class PickPlaceSkill final : public SkillController {
 public:
  enum Phase { kApproach, kDescend, kGrasp, kLift, kCarry, kLower, kRelease, kRetreat, kDone };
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
  int settled_ = 0;  // steps held at the release point (Subgoal::settle)
};

}  // namespace fdb::policies
