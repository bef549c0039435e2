// Take out: grasp the object where it stands in its container (shelf, fridge, rack) and lift
// it straight up until its bottom clears the container's region site, then hold it there.
#pragma once

#include "policies/skills/grasp.h"

namespace fdb::policies {

class TakeOutSkill final : public GraspLiftSkill {
 public:
  sim::Action Act(const sim::Observation& obs) override;
};

}  // namespace fdb::policies
