#include "policies/skills/pour.h"

namespace fdb::policies {

namespace {
constexpr double kCarryHeight = 0.22;  // the grasp point above the table top
constexpr double kTipAngle = 0.7;      // radians
}  // namespace

sim::Action PourSkill::Act(const sim::Observation& obs) {
  const sim::ObjectState& obj = obs.object(goal_.object);
  const sim::ObjectState& target = obs.site(goal_.target);
  const double carry_z = obs.table_top + kCarryHeight;
  const Eigen::Vector3d over(target.pos.x(), target.pos.y(), carry_z);
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  if (!GraspAndLift(obs, carry_z, &a)) return a;
  ++steps_;
  switch (phase_) {
    case kMove:
      a = MoveToward(obs, over, rot_, 1);
      if ((over - obs.ee_pos).head<2>().norm() < 0.008 || steps_ > 60) {
        // turn about the finger axis, the way that lowers the bottle's top (+x)
        const Eigen::Vector3d axis = rot_.col(1).normalized();
        const Eigen::Vector3d top = obj.quat.toRotationMatrix().col(0);
        const double sign = (Eigen::AngleAxisd(kTipAngle, axis) * top).z() < top.z() ? 1.0 : -1.0;
        tipped_ = Eigen::AngleAxisd(sign * kTipAngle, axis).toRotationMatrix() * rot_;
        Advance(kTurn);
      }
      break;
    case kTurn:
    case kHold:
      a = MoveToward(obs, over, tipped_, 1);
      if (phase_ == kTurn && steps_ > 20) Advance(kHold);
      break;
    default:
      break;
  }
  return a;
}

}  // namespace fdb::policies
