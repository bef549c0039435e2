#include "policies/skills/press.h"

namespace fdb::policies {

namespace {
constexpr double kApproachHeight = 0.08;  // fingertips above the button top
constexpr double kTipBelowSite = 0.011;   // the closed fingertips below the grip site
constexpr double kPushDepth = 0.008;
constexpr int kHoldSteps = 20;  // longer than the 10 steps a press must last
}  // namespace

const char* PressSkill::PhaseName() const {
  static const char* kNames[] = {"approach", "push", "hold", "retreat", "done"};
  return kNames[phase_];
}

void PressSkill::Start(const sim::Subgoal& goal, const SkillContext& context) {
  goal_ = goal;
  ctx_ = context;
  Advance(kApproach);
}

sim::Action PressSkill::Act(const sim::Observation& obs) {
  const Eigen::Vector3d top = obs.site(goal_.target).pos;
  const Eigen::Vector3d above = top + Eigen::Vector3d(0, 0, kTipBelowSite + kApproachHeight);
  const Eigen::Vector3d pushed = top + Eigen::Vector3d(0, 0, kTipBelowSite - kPushDepth);
  const Eigen::Matrix3d& rot = ctx_.home_rot;
  ++steps_;
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  switch (phase_) {
    case kApproach:
      a = MoveToward(obs, above, rot, 1);
      if ((above - obs.ee_pos).norm() < 0.008 || steps_ > 60) Advance(kPush);
      break;
    case kPush:
      a = MoveToward(obs, pushed, rot, 1, 0.5);
      if (obs.ee_pos.z() < pushed.z() + 0.004 || steps_ > 25) Advance(kHold);
      break;
    case kHold:
      a = MoveToward(obs, pushed, rot, 1);
      if (steps_ >= kHoldSteps) Advance(kRetreat);
      break;
    case kRetreat:
      a = MoveToward(obs, above, rot, 1);
      if (obs.ee_pos.z() > above.z() - 0.01 || steps_ > 30) Advance(kDone);
      break;
    case kDone:
      break;
  }
  return a;
}

}  // namespace fdb::policies
