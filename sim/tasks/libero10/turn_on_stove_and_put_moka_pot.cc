// LIBERO-10 task 2 (kitchen 3): turn on the stove and put the moka pot on it.
#include <cmath>

#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class TurnOnStoveAndPutMokaPot final : public Libero10Task {
 public:
  TurnOnStoveAndPutMokaPot()
      : Libero10Task({
            .id = 2,
            .name = "turn_on_stove_and_put_moka_pot",
            .instruction = "turn on the stove and put the moka pot on it",
            .scene = "kitchen_3.xml",
            .objects = {"moka_pot", "frypan"},
            .placements = {{"moka_pot", {.025, -.025, .075, .025}},
                           {"frypan", {-.075, -.275, -.025, -.225}}},
            .fixtures = {{"flat_stove", {-.21, .19, -.19, .21}}},
            // push the knob lever's tip toward the robot, then the pot onto the burner
            .plan = {{Skill::kTurnOn, "", "flat_stove_knob_tip", "flat_stove_knob_joint",
                      {-0.05, 0, 0}, {0, 0, 0}, 0.0, kKnobOn},
                     {Skill::kPickPlace, "moka_pot", "flat_stove_cook_region", "", {0, 0, 0},
                      kMokaPotTop}},
            .observed_sites = {"flat_stove_knob_tip"},
            .observed_joints = {"flat_stove_knob_joint"},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return q.JointPos("flat_stove_knob_joint") >= 0.5 &&
           OnRegion(q, "moka_pot", "flat_stove_cook_region", "flat_stove");
  }
};

}  // namespace

std::unique_ptr<Task> MakeTurnOnStoveAndPutMokaPot() {
  return std::make_unique<TurnOnStoveAndPutMokaPot>();
}

}  // namespace fdb::sim::libero10
