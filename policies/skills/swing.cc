#include "policies/skills/swing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fdb::policies {

namespace {
constexpr double kClearAbove = 0.10;  // above the target site while moving over the door
constexpr double kStandOff = 0.03;    // come down this far out from the door's face
constexpr double kGap = 0.012;        // the tool-centre point off the face while pushing
constexpr double kLead = 0.25;        // rad the pusher runs ahead of the door
constexpr double kOvershoot = 0.08;   // rad past the closed position it aims at, at most
constexpr double kTipDrop = 0.005;    // the tool-centre point sits above the contact point
constexpr double kSlowFrom = 0.3;     // rad from closed where the push starts slowing down
constexpr int kPressSteps = 5;        // steps pressed against the stop once past joint_goal
}  // namespace

const char* SwingSkill::PhaseName() const {
  static const char* kNames[] = {"rise", "above", "down", "swing", "back", "up", "done"};
  return kNames[phase_];
}

void SwingSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  rot_ = Eigen::AngleAxisd(goal.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * ctx_.home_rot;
  have_sign_ = false;
  pressed_ = 0;
  Advance(kRise);
}

sim::Action SwingSkill::Act(const sim::Observation& obs) {
  const double q = obs.joint(goal_.joint);
  if (!have_sign_) {
    sign_ = q < goal_.joint_goal ? 1.0 : -1.0;
    have_sign_ = true;
  }
  const sim::ObjectState& site = obs.site(goal_.target);
  const Eigen::Vector3d pivot = obs.site(goal_.pivot).pos;
  // the door's frame at the site: x along the door, y into the face the pusher presses
  const Eigen::Matrix3d r = site.quat.toRotationMatrix();
  Eigen::Vector3d along = r.col(0), push = r.col(1);
  along.z() = push.z() = 0;
  push.normalize();
  // the sense of rotation that closes it: pressing the face turns the door toward `push`
  const double sense = along.cross(push).z() >= 0 ? 1.0 : -1.0;
  const double left = std::max(0.0, sign_ * (goal_.joint_goal - q));
  const Eigen::Vector3d lift(0, 0, kTipDrop);
  const Eigen::Vector3d start = site.pos - kStandOff * push + lift;
  const bool passed = sign_ * (q - goal_.joint_goal) > 0;
  ++steps_;
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  switch (phase_) {
    case kRise: {
      const double z = std::max(obs.ee_pos.z(), site.pos.z() + kClearAbove);
      const Eigen::Vector3d up(obs.ee_pos.x(), obs.ee_pos.y(), z);
      a = MoveToward(obs, up, rot_, 1);
      const double rot_err = Eigen::AngleAxisd(rot_ * obs.ee_rot.transpose()).angle();
      if ((obs.ee_pos.z() > z - 0.015 && rot_err < 0.1) || steps_ > 40) Advance(kAbove);
      break;
    }
    case kAbove: {
      const Eigen::Vector3d above = start + Eigen::Vector3d(0, 0, kClearAbove);
      a = MoveToward(obs, above, rot_, 1);
      if ((above - obs.ee_pos).norm() < 0.01 || steps_ > 80) Advance(kDown);
      break;
    }
    case kDown:
      a = MoveToward(obs, start, rot_, 1);
      if ((start - obs.ee_pos).norm() < 0.006 || steps_ > 40) Advance(kSwing);
      break;
    case kSwing: {
      // the site turned ahead of the door about the pivot, never far past closed, and slower
      // over the last part of the way so that the door does not bounce off its stop
      const double lead = sense * std::min(kLead, left + kOvershoot);
      const Eigen::AngleAxisd turn(lead, Eigen::Vector3d::UnitZ());
      Eigen::Vector3d arm = site.pos - pivot;
      arm.z() = 0;
      const Eigen::Vector3d aim = pivot + turn * arm - kGap * (turn * push) +
                                  Eigen::Vector3d(0, 0, site.pos.z() - pivot.z()) + lift;
      const double gain = 0.6 * std::clamp(left / kSlowFrom, 0.35, 1.0);
      a = MoveToward(obs, aim, rot_, 1, gain);
      // once past, keep pressing a few steps while the door settles against its stop
      if (passed) ++pressed_;
      if (pressed_ >= kPressSteps || steps_ > 120) {
        hold_ = obs.ee_pos - 0.04 * push;
        Advance(kBack);
      }
      break;
    }
    case kBack:
      a = MoveToward(obs, hold_, rot_, 1);
      if ((hold_ - obs.ee_pos).norm() < 0.01 || steps_ > 20) Advance(kUp);
      break;
    case kUp: {
      const Eigen::Vector3d up = hold_ + Eigen::Vector3d(0, 0, kClearAbove);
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
