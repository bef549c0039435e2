#include "policies/skills/grasp.h"

#include <algorithm>
#include <cmath>

namespace fdb::policies {

namespace {
constexpr double kApproachHeight = 0.10;  // above the grasp point
constexpr double kTopMargin = 0.03;       // tall objects are grasped this far below their top
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Eigen::Vector3d GraspPoint(const sim::ObjectState& obj, double min_z) {
  Eigen::Vector3d p = obj.pos;
  const double top = obj.pos.z() + obj.half_extent.z();
  p.z() = std::max({p.z(), top - kTopMargin, min_z});
  return p;
}

Eigen::Matrix3d GraspRotation(const sim::ObjectState& obj, const Eigen::Matrix3d& home) {
  const Eigen::Matrix3d r = obj.quat.toRotationMatrix();
  const Eigen::Vector3d narrow = obj.half_extent.x() <= obj.half_extent.y() ? r.col(0) : r.col(1);
  const Eigen::Vector3d finger = home.col(1);
  double phi = std::atan2(narrow.y(), narrow.x()) - std::atan2(finger.y(), finger.x());
  // the jaw is symmetric: any turn modulo pi will do; keep it inside joint 7's range
  phi = std::remainder(phi, kPi);  // (-pi/2, pi/2]
  if (phi > 0.45) phi -= kPi;
  return Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * home;
}

const char* GraspLiftSkill::PhaseName() const {
  static const char* kNames[] = {"approach", "descend", "grasp",   "lift", "move",
                                 "lower",    "turn",    "release", "hold", "done"};
  return kNames[phase_];
}

void GraspLiftSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  Advance(kApproach);
}

bool GraspLiftSkill::GraspAndLift(const sim::Observation& obs, double lift_z, sim::Action* a) {
  const sim::ObjectState& obj = obs.object(goal_.object);
  ++steps_;
  switch (phase_) {
    case kApproach: {
      rot_ = GraspRotation(obj, ctx_.home_rot);
      const Eigen::Vector3d g = GraspPoint(obj, obs.table_top + 0.015);
      const Eigen::Vector3d above(g.x(), g.y(), g.z() + kApproachHeight);
      *a = MoveToward(obs, above, rot_, -1);
      const double rot_err = Eigen::AngleAxisd(rot_ * obs.ee_rot.transpose()).angle();
      if (((above - obs.ee_pos).norm() < 0.01 && rot_err < 0.05) || steps_ > 60) {
        grasp_ = g;
        grasp_below_ = g.z() - (obj.pos.z() - obj.half_extent.z());
        Advance(kDescend);
      }
      return false;
    }
    case kDescend:
      *a = MoveToward(obs, grasp_, rot_, -1);
      if ((grasp_ - obs.ee_pos).norm() < 0.006 || steps_ > 30) Advance(kGrasp);
      return false;
    case kGrasp:
      *a = MoveToward(obs, grasp_, rot_, 1);
      if (steps_ >= 6) Advance(kLift);
      return false;
    case kLift: {
      const Eigen::Vector3d up(grasp_.x(), grasp_.y(), lift_z);
      *a = MoveToward(obs, up, rot_, 1);
      if (std::abs(obs.ee_pos.z() - lift_z) < 0.015 || steps_ > 50) Advance(kMove);
      return false;
    }
    default:
      return true;
  }
}

}  // namespace fdb::policies
