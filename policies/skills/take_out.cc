#include "policies/skills/take_out.h"

#include <algorithm>

namespace fdb::policies {

namespace {
constexpr double kClearance = 0.06;  // the object's bottom above the container region
constexpr double kMinLift = 0.12;    // above the grasp point
}  // namespace

sim::Action TakeOutSkill::Act(const sim::Observation& obs) {
  const sim::ObjectState& region = obs.site(goal_.target);
  const double top = region.pos.z() + region.half_extent.z();
  const double lift_z = std::max(grasp_.z() + kMinLift, top + grasp_below_ + kClearance);
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  if (!GraspAndLift(obs, lift_z, &a)) return a;
  // hold the object above the container
  if (phase_ != kHold) Advance(kHold);
  ++steps_;
  return MoveToward(obs, Eigen::Vector3d(grasp_.x(), grasp_.y(), lift_z), rot_, 1);
}

}  // namespace fdb::policies
