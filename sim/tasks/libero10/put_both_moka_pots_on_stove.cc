// LIBERO-10 task 8 (kitchen 8): put both moka pots on the stove. The stove starts turned on
// and must stay on.
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutBothMokaPotsOnStove final : public Libero10Task {
 public:
  PutBothMokaPotsOnStove()
      : Libero10Task({
            .id = 8,
            .name = "put_both_moka_pots_on_stove",
            .instruction = "put both moka pots on the stove",
            .scene = "kitchen_8.xml",
            .objects = {"moka_pot_1", "moka_pot_2"},
            .placements = {{"moka_pot_1", {-.075, .225, -.025, .275}},
                           {"moka_pot_2", {.025, .025, .075, .075}}},
            .fixtures = {{"flat_stove", {-.21, -.21, -.19, -.19}}},
            // side by side along x on the burner; handles point -x, so 0.06 apart clears them
            .plan = {{Skill::kPickPlace, "moka_pot_1", "flat_stove_cook_region", "",
                      {0.06, 0, 0}, kMokaPotTop},
                     {Skill::kPickPlace, "moka_pot_2", "flat_stove_cook_region", "",
                      {-0.06, 0, 0}, kMokaPotTop}},
            .observed_joints = {"flat_stove_knob_joint"},
        }) {}
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    SetJointUniform(scene, d, "flat_stove_knob_joint", 0.5, 2.1, rng);  // starts turned on
  }
  bool Success(const SceneQuery& q) const override {
    return OnRegion(q, "moka_pot_1", "flat_stove_cook_region", "flat_stove") &&
           OnRegion(q, "moka_pot_2", "flat_stove_cook_region", "flat_stove") &&
           q.JointPos("flat_stove_knob_joint") >= 0.5;
  }
};

}  // namespace

std::unique_ptr<Task> MakePutBothMokaPotsOnStove() {
  return std::make_unique<PutBothMokaPotsOnStove>();
}

}  // namespace fdb::sim::libero10
