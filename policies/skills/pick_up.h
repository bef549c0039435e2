// Pick up: grasp the object (a card in its holder, ...) and lift it well above the table,
// then hold it.
#pragma once

#include "policies/skills/grasp.h"

namespace fdb::policies {

class PickUpSkill final : public GraspLiftSkill {
 public:
  sim::Action Act(const sim::Observation& obs) override;
};

}  // namespace fdb::policies
