// Insert: grasp a long object (a flower by its stem) high, lift it until its bottom clears
// the opening site, carry it above the opening, lower it in, release and back away upward.
#pragma once

#include "policies/skills/grasp.h"

namespace fdb::policies {

class InsertSkill final : public GraspLiftSkill {
 public:
  sim::Action Act(const sim::Observation& obs) override;
};

}  // namespace fdb::policies
