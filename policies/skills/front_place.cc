#include "policies/skills/front_place.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fdb::policies {

namespace {
constexpr double kBehind = 0.10;           // the fingertips start this far behind the grasp
constexpr double kAboveBehind = 0.06;      // ... and come down to it from this high
constexpr double kMinLift = 0.03;          // the object's lift off the table before it moves
constexpr double kFloorClearance = 0.005;  // object bottom above the region's floor
constexpr double kFrontDepth = 0.21;       // carried this far in front of the place point
constexpr double kCarryRise = 0.06;        // ... and this much higher until it is in front
}  // namespace

Eigen::Matrix3d PitchedRotation(const Eigen::Vector3d& dir, double pitch,
                                const Eigen::Matrix3d& home) {
  // pitching about world y tilts the downward tool axis toward +x; the turn about z aims it
  const Eigen::Matrix3d pitched =
      Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * home;
  return Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Eigen::Vector3d::UnitZ())
             .toRotationMatrix() *
         pitched;
}

const char* FrontPlaceSkill::PhaseName() const {
  static const char* kNames[] = {"approach", "descend", "reach",   "grasp",   "lift",
                                 "carry",    "insert",  "release", "retreat", "done"};
  return kNames[phase_];
}

void FrontPlaceSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  leg_ = 0;
  Advance(kApproach);
}

sim::Action FrontPlaceSkill::Act(const sim::Observation& obs) {
  const sim::ObjectState& obj = obs.object(goal_.object);
  const sim::ObjectState& target = obs.site(goal_.target);
  const Eigen::Vector3d grip(goal_.grasp_offset[0], goal_.grasp_offset[1], goal_.grasp_offset[2]);
  // the grasp: pitched toward the object's origin from the handle
  Eigen::Vector3d toward(-grip.x(), -grip.y(), 0.0);
  toward.normalize();
  const Eigen::Matrix3d grasp_rot = PitchedRotation(toward, kFrontPitch, ctx_.home_rot);
  const Eigen::Vector3d grasp = obj.pos + grip;
  const Eigen::Vector3d behind = grasp - kBehind * toward;
  // the way in: along the target site's +y turned by the subgoal's yaw, the object turned
  // with the hand to face it
  Eigen::Vector3d in = Eigen::AngleAxisd(goal_.yaw, Eigen::Vector3d::UnitZ()) *
                       target.quat.toRotationMatrix().col(1);
  in.z() = 0;
  in.normalize();
  const Eigen::Matrix3d in_rot = PitchedRotation(in, kFrontPitch, ctx_.home_rot);
  const double turn = std::atan2(in.y(), in.x()) - std::atan2(toward.y(), toward.x());
  const Eigen::Vector3d grip_in = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * grip;
  Eigen::Vector3d place = target.pos + Eigen::Vector3d(goal_.place_offset[0], goal_.place_offset[1],
                                                       goal_.place_offset[2]);
  // carried upright, its bottom just above the region's floor, below the opening's roof
  place.z() = target.pos.z() - target.half_extent.z() + obj.half_extent.z() + kFloorClearance +
              goal_.place_offset[2];
  const Eigen::Vector3d place_tcp = place + grip_in;
  const Eigen::Vector3d front = place_tcp - kFrontDepth * in;
  const double high_z = place_tcp.z() + kCarryRise;
  auto rot_err = [&](const Eigen::Matrix3d& r) {
    return Eigen::AngleAxisd(r * obs.ee_rot.transpose()).angle();
  };
  ++steps_;
  sim::Action a = {0, 0, 0, 0, 0, 0, -1};
  switch (phase_) {
    case kApproach: {
      const Eigen::Vector3d above = behind + Eigen::Vector3d(0, 0, kAboveBehind);
      a = MoveToward(obs, above, grasp_rot, -1);
      if (((above - obs.ee_pos).norm() < 0.015 && rot_err(grasp_rot) < 0.08) || steps_ > 80)
        Advance(kDescend);
      break;
    }
    case kDescend:
      a = MoveToward(obs, behind, grasp_rot, -1);
      if ((behind - obs.ee_pos).norm() < 0.008 || steps_ > 40) Advance(kReach);
      break;
    case kReach:
      a = MoveToward(obs, grasp, grasp_rot, -1, 0.6);
      if ((grasp - obs.ee_pos).norm() < 0.006 || steps_ > 40) {
        grasp_ = grasp;
        Advance(kGrasp);
      }
      break;
    case kGrasp:
      a = MoveToward(obs, grasp_, grasp_rot, 1);
      if (steps_ >= 8) Advance(kLift);
      break;
    case kLift: {
      const Eigen::Vector3d up(grasp_.x(), grasp_.y(), std::max(high_z, grasp_.z() + kMinLift));
      a = MoveToward(obs, up, grasp_rot, 1);
      if (std::abs(obs.ee_pos.z() - up.z()) < 0.01 || steps_ > 40) Advance(kCarry);
      break;
    }
    case kCarry: {
      // straight back to the line in front of the opening (keeping the side-to-side
      // position, so the object never cuts the fixture's corner), along it, then down to the
      // height of the way in; high while the hand is close to the robot, where the wrist
      // bends the most
      const Eigen::Vector3d side(-in.y(), in.x(), 0.0);
      Eigen::Vector3d goal = front;
      if (leg_ == 0) goal = front + side * side.dot(obs.ee_pos - front);
      if (leg_ < 2) goal.z() = high_z;
      a = MoveToward(obs, goal, in_rot, 1);
      if (leg_ < 2 && (goal - obs.ee_pos).norm() < 0.02) ++leg_;
      if ((leg_ == 2 && (front - obs.ee_pos).norm() < 0.01 && rot_err(in_rot) < 0.05) ||
          steps_ > 120)
        Advance(kInsert);
      break;
    }
    case kInsert:
      a = MoveToward(obs, place_tcp, in_rot, 1, 0.5);
      if ((place_tcp - obs.ee_pos).norm() < 0.008 || steps_ > 60) Advance(kRelease);
      break;
    case kRelease:
      a = MoveToward(obs, obs.ee_pos, in_rot, -1);
      if (steps_ >= 8) Advance(kRetreat);
      break;
    case kRetreat:
      // back out the way it went in, the open fingers sliding off the handle
      a = MoveToward(obs, front, in_rot, -1);
      if ((front - obs.ee_pos).norm() < 0.015 || steps_ > 50) Advance(kDone);
      break;
    case kDone:
      break;
  }
  return a;
}

}  // namespace fdb::policies
