// Pick and place through a front opening (sim::Approach::kFront): the gripper pitches forward
// by kFrontPitch, closes on the object's handle from behind it, lifts it clear of the table,
// carries it in front of the target's opening (the target site's -y side), turning to point
// along the way in (the site's +y turned about z by the subgoal's yaw), slides it in below the
// roof, lets go and backs out the way it came. The pitch keeps the hand and wrist behind and
// above the tool-centre point, so they stay out of the opening while the object goes in; the
// Panda's wrist (joint 6 stops at 3.75 rad) cannot hold its hand level this low in front of
// it, but pitched 30 degrees it can.
#pragma once

#include <Eigen/Core>

#include "policies/skills/skill.h"

namespace fdb::policies {

inline constexpr double kFrontPitch = 0.5236;  // rad from pointing down (30 degrees)

// `home` (pointing down) pitched by `pitch` toward the horizontal `dir`, the finger axis kept
// horizontal.
Eigen::Matrix3d PitchedRotation(const Eigen::Vector3d& dir, double pitch,
                                const Eigen::Matrix3d& home);

class FrontPlaceSkill final : public SkillController {
 public:
  // clang-format off
  enum Phase {
    kApproach, kDescend, kReach, kGrasp, kLift, kCarry, kInsert, kRelease, kRetreat, kDone
  };
  // clang-format on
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
  Eigen::Vector3d grasp_ = Eigen::Vector3d::Zero();  // fixed when the fingers close
  int leg_ = 0;  // carry: back to the line in front of the opening, along it, down
};

}  // namespace fdb::policies
