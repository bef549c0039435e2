// LIBERO-10 task 3 (kitchen 4): put the black bowl in the bottom drawer of the cabinet and close
// it. The drawer starts open (q in [-0.16, -0.14]).
#include <cmath>

#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutBowlInDrawerAndClose final : public Libero10Task {
 public:
  PutBowlInDrawerAndClose()
      : Libero10Task({
            .id = 3,
            .name = "put_bowl_in_drawer_and_close",
            .instruction = "put the black bowl in the bottom drawer of the cabinet and close it",
            .scene = "kitchen_4.xml",
            .objects = {"black_bowl", "wine_bottle"},
            .placements = {{"black_bowl", {.005, -.075, .055, -.025}},
                           {"wine_bottle", {-.175, .025, -.125, .075}}},
            .fixtures = {{"white_cabinet", {-.01, .29, .01, .31}},
                         {"wine_rack", {-.11, -.31, -.09, -.29}, M_PI}},
            // the bowl by its rim into the open drawer, then the front panel pushed along +y
            // high on the panel, with the hand turned so its long side runs along x
            // (in the part of the open drawer that sticks out of the carcass)
            .plan = {{Skill::kPickPlace, "black_bowl", "white_cabinet_bottom_region", "",
                      {0, -0.02, 0}, kBowlRim},
                     {Skill::kClose, "", "white_cabinet_bottom_handle", "white_cabinet_bottom_joint",
                      {0, 0.19, 0}, {0, 0, 0}, -M_PI / 2, 0.005}},
            .observed_sites = {"white_cabinet_bottom_handle"},
            .observed_joints = {"white_cabinet_bottom_joint"},
        }) {}
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    SetJointUniform(scene, d, "white_cabinet_bottom_joint", -0.16, -0.14, rng);  // open
  }
  bool Success(const SceneQuery& q) const override {
    return q.JointPos("white_cabinet_bottom_joint") > 0.0 &&
           In(q, "black_bowl", "white_cabinet_bottom_region");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutBowlInDrawerAndClose() {
  return std::make_unique<PutBowlInDrawerAndClose>();
}

}  // namespace fdb::sim::libero10
