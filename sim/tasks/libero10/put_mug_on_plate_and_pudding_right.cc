// LIBERO-10 task 6 (living room 6): put the white mug on the plate and put the chocolate
// pudding to the right of the plate (the table region (.10, .05, .20, .15)).
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutMugOnPlateAndPuddingRight final : public Libero10Task {
 public:
  PutMugOnPlateAndPuddingRight()
      : Libero10Task({
            .id = 6,
            .name = "put_mug_on_plate_and_pudding_right",
            .instruction = "put the white mug on the plate and put the chocolate pudding to the "
                           "right of the plate",
            .scene = "living_room_6.xml",
            .objects = {"porcelain_mug", "chocolate_pudding", "plate", "red_coffee_mug"},
            .placements = {{"plate", {.125, -.025, .175, .025}},
                           {"porcelain_mug", {-.125, -.175, -.075, -.125}},
                           {"chocolate_pudding", {-.075, .075, -.025, .125}},
                           {"red_coffee_mug", {-.225, -.025, -.175, .025}}},
            .plan = {{Skill::kPickPlace, "porcelain_mug", "plate_top", "", {0, 0, 0}, kMugRim},
                     {Skill::kPickPlace, "chocolate_pudding", "plate_right_region", "",
                      {0, 0, 0}}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return OnObject(q, "porcelain_mug", "plate") &&
           OnRegion(q, "chocolate_pudding", "plate_right_region");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutMugOnPlateAndPuddingRight() {
  return std::make_unique<PutMugOnPlateAndPuddingRight>();
}

}  // namespace fdb::sim::libero10
