#include "policies/skills/pick_place.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace fdb::policies {

namespace {
constexpr double kCarryHeight = 0.25;     // above the table top
constexpr double kApproachHeight = 0.10;  // above the grasp point
constexpr double kReleaseClearance = 0.02;
constexpr double kMinGraspHeight = 0.015;
constexpr double kHandAboveTcp = 0.046;  // the hand's underside, above the tool-centre point  // fingertips reach 11 mm below the grasp point
}  // namespace

const char* PickPlaceSkill::PhaseName() const {
  static const char* kNames[] = {"approach", "descend", "grasp",   "lift", "carry",
                                 "lower",    "release", "retreat", "done"};
  return kNames[phase_];
}

void PickPlaceSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  settled_ = 0;
  Advance(kApproach);
}

sim::Action PickPlaceSkill::Act(const sim::Observation& obs) {
  const sim::ObjectState& obj = obs.object(goal_.object);
  const sim::ObjectState& target = obs.site(goal_.target);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(goal_.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * ctx_.home_rot;
  const Eigen::Vector3d offset(goal_.place_offset[0], goal_.place_offset[1],
                               goal_.place_offset[2]);
  // carry high enough that the object's bottom clears the target's top
  const double target_top = target.pos.z() + target.half_extent.z();
  // carried, the object reaches this far below the tool-centre point
  const double below_tcp = obj.half_extent.z() + goal_.grasp_offset[2];
  double carry_z = std::max(obs.table_top + kCarryHeight, target_top + below_tcp + 0.05);
  // and over what already stands at the target (the first of two pots on a burner), but not
  // over what rides in the carried object (a carrot in a bowl carried to a plate)
  for (const sim::ObjectState& o : obs.objects) {
    if (o.name == goal_.object || (o.pos - target.pos).head<2>().norm() > 0.2) continue;
    const bool rides = (o.pos - obj.pos).head<2>().norm() < obj.half_extent.head<2>().minCoeff() &&
                       o.pos.z() > obj.pos.z() - obj.half_extent.z();
    if (rides) continue;
    carry_z = std::max(carry_z, o.pos.z() + o.half_extent.z() + below_tcp + 0.03);
  }
  // flat objects are grasped high enough that the fingertips clear the table
  const Eigen::Vector3d grip(goal_.grasp_offset[0], goal_.grasp_offset[1],
                             goal_.grasp_offset[2]);
  Eigen::Vector3d grasp = obj.pos + grip;
  grasp.z() = std::max(grasp.z(), obs.table_top + kMinGraspHeight);
  const Eigen::Vector3d above_obj(grasp.x(), grasp.y(), grasp.z() + kApproachHeight);
  // the tool-centre point carries the object's origin at `grip` from itself
  const Eigen::Vector3d place = target.pos + offset + grip;
  // lower until the object's bottom clears the region's floor by kReleaseClearance
  const double floor_z = target.pos.z() - target.half_extent.z();
  // ... but never with the hand (it starts kHandAboveTcp above the tool-centre point and
  // reaches 0.1 m to either side) below the target's top, where a container's walls are
  const double release_z = std::max(
      floor_z + obj.half_extent.z() + kReleaseClearance + grip.z() + offset.z(),
      target_top - kHandAboveTcp + 0.01);
  const Eigen::Vector3d release(place.x(), place.y(), release_z);
  ++steps_;
  sim::Action a = {0, 0, 0, 0, 0, 0, -1};
  switch (phase_) {
    case kApproach:
      a = MoveToward(obs, above_obj, rot, -1);
      if ((above_obj - obs.ee_pos).norm() < 0.01 || steps_ > 80) Advance(kDescend);
      break;
    case kDescend:
      a = MoveToward(obs, grasp, rot, -1);
      if ((grasp - obs.ee_pos).norm() < 0.006 || steps_ > 40) Advance(kGrasp);
      break;
    case kGrasp:
      a = MoveToward(obs, grasp, rot, 1);
      if (steps_ >= 8) Advance(kLift);
      break;
    case kLift: {
      const Eigen::Vector3d up(obs.ee_pos.x(), obs.ee_pos.y(), carry_z);
      a = MoveToward(obs, up, rot, 1);
      if (std::abs(obs.ee_pos.z() - carry_z) < 0.02 || steps_ > 60) Advance(kCarry);
      break;
    }
    case kCarry: {
      const Eigen::Vector3d over(place.x(), place.y(), carry_z);
      a = MoveToward(obs, over, rot, 1);
      if ((over - obs.ee_pos).head<2>().norm() < 0.01 || steps_ > 100) Advance(kLower);
      break;
    }
    case kLower:
      if (goal_.settle == 0) {
        a = MoveToward(obs, release, rot, 1);
        if (obs.ee_pos.z() < release.z() + 0.01 || steps_ > 60) Advance(kRelease);
        break;
      }
      a = MoveToward(obs, release, rot, 1, 0.5);
      if (settled_ == 0 && (obs.ee_pos.z() < release.z() + 0.005 || steps_ > 80)) settled_ = 1;
      if (settled_ > 0 && settled_++ > goal_.settle) Advance(kRelease);
      break;
    case kRelease:
      a = MoveToward(obs, obs.ee_pos, rot, -1);
      if (steps_ >= 6) Advance(kRetreat);
      break;
    case kRetreat: {
      // straight up until the open fingers clear the released object's top
      const double clear_z = std::max(carry_z - 0.03, obj.pos.z() + obj.half_extent.z() + 0.04);
      const Eigen::Vector3d up(obs.ee_pos.x(), obs.ee_pos.y(), clear_z + 0.03);
      a = MoveToward(obs, up, rot, -1);
      if (obs.ee_pos.z() > clear_z || steps_ > 40) Advance(kDone);
      break;
    }
    case kDone:
      break;
  }
  return a;
}

}  // namespace fdb::policies
