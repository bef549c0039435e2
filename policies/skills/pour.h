// Pour: grasp a bottle lying on its side, lift it, carry it above the target (the pan) and
// tip it about the finger axis so that its bottom rises above its top; the bottle's local +x
// points to its top (the spout). Holds the tipped bottle.
#pragma once

#include "policies/skills/grasp.h"

namespace fdb::policies {

class PourSkill final : public GraspLiftSkill {
 public:
  sim::Action Act(const sim::Observation& obs) override;

 private:
  Eigen::Matrix3d tipped_ = Eigen::Matrix3d::Identity();
};

}  // namespace fdb::policies
