#include "policies/skills/push.h"

#include <Eigen/Geometry>

namespace fdb::policies {

namespace {
constexpr double kStandOff = 0.03;   // start this far behind the point, against the push
constexpr double kAboveHeight = 0.08;
constexpr double kTipDrop = 0.005;   // the tool-centre point sits above the contact point
}  // namespace

const char* PushSkill::PhaseName() const {
  static const char* kNames[] = {"above", "down", "push", "back", "up", "done"};
  return kNames[phase_];
}

void PushSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  rot_ = Eigen::AngleAxisd(goal.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * ctx_.home_rot;
  push_ = Eigen::Vector3d(goal.place_offset[0], goal.place_offset[1], goal.place_offset[2]);
  have_start_ = false;
  Advance(kAbove);
}

sim::Action PushSkill::Act(const sim::Observation& obs) {
  const double q = obs.joint(goal_.joint);
  if (!have_start_) {
    // the contact point and direction are fixed when the skill starts
    start_ = obs.site(goal_.target).pos;
    sign_ = q < goal_.joint_goal ? 1.0 : -1.0;
    have_start_ = true;
  }
  const Eigen::Vector3d dir = push_.normalized();
  const Eigen::Vector3d contact = start_ - kStandOff * dir + Eigen::Vector3d(0, 0, kTipDrop);
  const bool passed = sign_ * (q - goal_.joint_goal) > 0;
  ++steps_;
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  switch (phase_) {
    case kAbove: {
      const Eigen::Vector3d above = contact + Eigen::Vector3d(0, 0, kAboveHeight);
      a = MoveToward(obs, above, rot_, 1);
      if ((above - obs.ee_pos).norm() < 0.01 || steps_ > 80) Advance(kDown);
      break;
    }
    case kDown:
      a = MoveToward(obs, contact, rot_, 1);
      if ((contact - obs.ee_pos).norm() < 0.006 || steps_ > 40) Advance(kPush);
      break;
    case kPush: {
      const Eigen::Vector3d end = contact + push_ + kStandOff * dir;
      a = MoveToward(obs, end, rot_, 1, 0.6);
      if (passed || steps_ > 80) {
        hold_ = obs.ee_pos - 0.04 * dir;
        Advance(kBack);
      }
      break;
    }
    case kBack:
      a = MoveToward(obs, hold_, rot_, 1);
      if ((hold_ - obs.ee_pos).norm() < 0.01 || steps_ > 20) Advance(kUp);
      break;
    case kUp: {
      const Eigen::Vector3d up = hold_ + Eigen::Vector3d(0, 0, kAboveHeight);
      a = MoveToward(obs, up, rot_, 1);
      if ((up - obs.ee_pos).norm() < 0.015 || steps_ > 40) Advance(kDone);
      break;
    }
    case kDone:
      break;
  }
  return a;
}

}  // namespace fdb::policies
