// Helpers shared by the VLABench skills (take-out, pick-up, pour, insert, press): where to
// grasp an object and how to turn the gripper so that its fingers close across the object's
// narrower horizontal side.
#pragma once

#include <Eigen/Core>

#include "policies/skills/skill.h"

namespace fdb::policies {

// The grasp point: the object's origin, raised toward the top of a tall collision box (so
// that objects standing in racks are held above the rack), never lower than `min_z`.
Eigen::Vector3d GraspPoint(const sim::ObjectState& obj, double min_z);

// `home` turned about the world z axis so that the finger axis (its y column) lies along the
// object's narrower horizontal axis; the turn stays inside the Panda's wrist range.
Eigen::Matrix3d GraspRotation(const sim::ObjectState& obj, const Eigen::Matrix3d& home);

// A grasp-and-lift state machine the VLABench skills build on: approach above the grasp
// point, descend, close, lift to `lift_z`; subclasses take over at kHold.
class GraspLiftSkill : public SkillController {
 public:
  enum Phase { kApproach, kDescend, kGrasp, kLift, kMove, kLower, kTurn, kRelease, kHold, kDone };
  void Start(const sim::Subgoal& goal, const SkillContext& context) override;
  bool Done() const override { return phase_ == kDone; }
  int Phase() const override { return phase_; }
  int NumPhases() const override { return kDone + 1; }
  const char* PhaseName() const override;

 protected:
  // the grasp and lift phases; returns true (and leaves `a` unset) once lifted to lift_z
  bool GraspAndLift(const sim::Observation& obs, double lift_z, sim::Action* a);
  void Advance(enum Phase next) {
    phase_ = next;
    steps_ = 0;
  }
  sim::Subgoal goal_;
  SkillContext ctx_;
  enum Phase phase_ = kApproach;
  int steps_ = 0;
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();  // the grasp orientation
  Eigen::Vector3d grasp_ = Eigen::Vector3d::Zero();    // fixed when the descent starts
  double grasp_below_ = 0;  // the object's bottom below the grasp point, at the grasp
};

}  // namespace fdb::policies
