#include "policies/skills/insert.h"

#include <algorithm>
#include <cmath>

namespace fdb::policies {

namespace {
constexpr double kClearance = 0.05;  // the object's bottom above the opening while carried
constexpr double kFloorGap = 0.03;   // the object's bottom above the opening's floor at release
}  // namespace

sim::Action InsertSkill::Act(const sim::Observation& obs) {
  const sim::ObjectState& opening = obs.site(goal_.target);
  const double top = opening.pos.z() + opening.half_extent.z();
  const double bottom = opening.pos.z() - opening.half_extent.z();
  const double carry_z = std::max(grasp_.z() + 0.1, top + grasp_below_ + kClearance);
  const Eigen::Vector3d over(opening.pos.x(), opening.pos.y(), carry_z);
  const Eigen::Vector3d release(opening.pos.x(), opening.pos.y(),
                                bottom + kFloorGap + grasp_below_);
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  if (!GraspAndLift(obs, carry_z, &a)) return a;
  ++steps_;
  switch (phase_) {
    case kMove:
      a = MoveToward(obs, over, rot_, 1);
      if ((over - obs.ee_pos).head<2>().norm() < 0.006 || steps_ > 60) Advance(kLower);
      break;
    case kLower:
      a = MoveToward(obs, release, rot_, 1, 0.5);
      if (obs.ee_pos.z() < release.z() + 0.01 || steps_ > 50) Advance(kRelease);
      break;
    case kRelease:
      a = MoveToward(obs, obs.ee_pos, rot_, -1);
      if (steps_ >= 6) Advance(kHold);
      break;
    case kHold:
      a = MoveToward(obs, Eigen::Vector3d(release.x(), release.y(), carry_z), rot_, -1);
      if (obs.ee_pos.z() > carry_z - 0.03 || steps_ > 40) Advance(kDone);
      break;
    default:
      break;
  }
  return a;
}

}  // namespace fdb::policies
