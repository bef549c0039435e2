#include <algorithm>

#include "core/error.h"
#include "policies/skills/front_place.h"
#include "policies/skills/insert.h"
#include "policies/skills/pick_place.h"
#include "policies/skills/push.h"
#include "policies/skills/pick_up.h"
#include "policies/skills/pour.h"
#include "policies/skills/press.h"
#include "policies/skills/skill.h"
#include "policies/skills/swing.h"
#include "policies/skills/take_out.h"

namespace fdb::policies {

sim::Action MoveToward(const sim::Observation& obs, const Eigen::Vector3d& target,
                       const Eigen::Matrix3d& rot, double gripper, double gain) {
  const Eigen::Vector3d dp = gain * (target - obs.ee_pos) / 0.05;
  const Eigen::AngleAxisd dr(rot * obs.ee_rot.transpose());
  const Eigen::Vector3d rv = dr.axis() * dr.angle() / 0.5;
  sim::Action a;
  const double scale = std::max(1.0, dp.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i) {
    a[i] = dp[i] / scale;
    a[3 + i] = std::clamp(rv[i], -1.0, 1.0);
  }
  a[6] = std::clamp(gripper, -1.0, 1.0);
  return a;
}

std::unique_ptr<SkillController> MakeSkill(sim::Skill skill) {
  switch (skill) {
    case sim::Skill::kPickPlace:
      return std::make_unique<PickPlaceSkill>();
    case sim::Skill::kTurnOn:
    case sim::Skill::kClose:
      return std::make_unique<PushSkill>();
    case sim::Skill::kTakeOut:
      return std::make_unique<TakeOutSkill>();
    case sim::Skill::kPickUp:
      return std::make_unique<PickUpSkill>();
    case sim::Skill::kPress:
      return std::make_unique<PressSkill>();
    case sim::Skill::kPour:
      return std::make_unique<PourSkill>();
    case sim::Skill::kInsert:
      return std::make_unique<InsertSkill>();
    default:
      throw Error(std::string("the scripted expert has no controller for skill '") +
                  sim::SkillName(skill) + "'");
  }
}

std::unique_ptr<SkillController> MakeSkill(const sim::Subgoal& goal) {
  if (goal.skill == sim::Skill::kPickPlace && goal.approach == sim::Approach::kFront)
    return std::make_unique<FrontPlaceSkill>();
  if (goal.skill == sim::Skill::kClose && !goal.pivot.empty())
    return std::make_unique<SwingSkill>();
  return MakeSkill(goal.skill);
}

}  // namespace fdb::policies
