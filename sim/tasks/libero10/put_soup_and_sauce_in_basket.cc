// LIBERO-10 task 0 (living room 2): put both the alphabet soup and the tomato sauce in the
// basket. Regions and goal from shared/reference/libero10.md.
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutSoupAndSauceInBasket final : public Libero10Task {
 public:
  PutSoupAndSauceInBasket()
      : Libero10Task({
            .id = 0,
            .name = "put_soup_and_sauce_in_basket",
            .instruction = "put both the alphabet soup and the tomato sauce in the basket",
            .scene = "living_room_2.xml",
            .objects = {"alphabet_soup", "tomato_sauce", "basket", "cream_cheese", "ketchup",
                        "milk", "orange_juice", "butter"},
            .placements = LivingRoom2Placements(),
            // side by side along x, so the open fingers (which spread along y) clear the
            // first can
            .plan = {{Skill::kPickPlace, "alphabet_soup", "basket_contain", "", {-0.035, 0, 0}},
                     {Skill::kPickPlace, "tomato_sauce", "basket_contain", "", {0.035, 0, 0}}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return In(q, "alphabet_soup", "basket_contain") && In(q, "tomato_sauce", "basket_contain");
  }
};

}  // namespace

std::vector<Placement> LivingRoom2Placements() {
  return {{"basket", {-.01, .25, .01, .27}},
          {"alphabet_soup", {-.125, -.175, -.075, -.125}},
          {"tomato_sauce", {-.125, .025, -.075, .075}},
          {"cream_cheese", {.075, -.225, .125, -.175}},
          {"ketchup", {-.275, -.175, -.225, -.125}},
          {"milk", {.025, -.125, .075, -.075}},
          {"orange_juice", {-.025, -.275, .025, -.225}},
          {"butter", {.025, .025, .075, .075}}};
}

std::unique_ptr<Task> MakePutSoupAndSauceInBasket() {
  return std::make_unique<PutSoupAndSauceInBasket>();
}

}  // namespace fdb::sim::libero10
