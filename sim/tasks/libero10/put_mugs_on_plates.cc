// LIBERO-10 task 4 (living room 5): put the white mug on the left plate and put the yellow and
// white mug on the right plate. The red coffee mug is a distractor; "left" is -y (LIBERO's
// agentview shows +y on the right).
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutMugsOnPlates final : public Libero10Task {
 public:
  PutMugsOnPlates()
      : Libero10Task({
            .id = 4,
            .name = "put_mugs_on_plates",
            .instruction = "put the white mug on the left plate and put the yellow and white mug "
                           "on the right plate",
            .scene = "living_room_5.xml",
            .objects = {"porcelain_mug", "white_yellow_mug", "plate_1", "plate_2",
                        "red_coffee_mug"},
            .placements = {{"plate_1", {-.025, -.325, .025, -.275}},
                           {"plate_2", {-.025, .275, .025, .325}},
                           {"porcelain_mug", {-.125, -.175, -.075, -.125}},
                           {"white_yellow_mug", {-.075, .075, -.025, .125}},
                           {"red_coffee_mug", {-.225, -.025, -.175, .025}}},
            .plan = {{Skill::kPickPlace, "porcelain_mug", "plate_1_top", "", {0, 0, 0}, kMugRim},
                     {Skill::kPickPlace, "white_yellow_mug", "plate_2_top", "", {0, 0, 0},
                      kMugRim}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return OnObject(q, "porcelain_mug", "plate_1") && OnObject(q, "white_yellow_mug", "plate_2");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutMugsOnPlates() { return std::make_unique<PutMugsOnPlates>(); }

}  // namespace fdb::sim::libero10
