#include "policies/skills/pick_up.h"

namespace fdb::policies {

namespace {
constexpr double kLiftHeight = 0.25;  // the grasp point above the table top
}  // namespace

sim::Action PickUpSkill::Act(const sim::Observation& obs) {
  const double lift_z = obs.table_top + kLiftHeight;
  sim::Action a = {0, 0, 0, 0, 0, 0, 1};
  if (!GraspAndLift(obs, lift_z, &a)) return a;
  if (phase_ != kHold) Advance(kHold);
  ++steps_;
  return MoveToward(obs, Eigen::Vector3d(grasp_.x(), grasp_.y(), lift_z), rot_, 1);
}

}  // namespace fdb::policies
