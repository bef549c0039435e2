// LIBERO-10 task 7 (living room 1): put both the alphabet soup and the cream cheese box in the
// basket.
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutSoupAndCheeseInBasket final : public Libero10Task {
 public:
  PutSoupAndCheeseInBasket()
      : Libero10Task({
            .id = 7,
            .name = "put_soup_and_cheese_in_basket",
            .instruction = "put both the alphabet soup and the cream cheese box in the basket",
            .scene = "living_room_1.xml",
            .objects = {"alphabet_soup", "cream_cheese", "basket", "tomato_sauce", "ketchup"},
            .placements = {{"basket", {-.01, .25, .01, .27}},
                           {"alphabet_soup", {.025, -.125, .075, -.075}},
                           {"cream_cheese", {-.175, .035, -.125, .085}},
                           {"tomato_sauce", {.075, -.225, .125, -.175}},
                           {"ketchup", {-.225, -.175, -.175, -.125}}},
            // the flat cheese first, at +y; the can beside it at -y, its open fingers passing
            // over the cheese
            .plan = {{Skill::kPickPlace, "cream_cheese", "basket_contain", "", {0, 0.035, 0}},
                     {Skill::kPickPlace, "alphabet_soup", "basket_contain", "", {0, -0.035, 0}}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return In(q, "alphabet_soup", "basket_contain") && In(q, "cream_cheese", "basket_contain");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutSoupAndCheeseInBasket() {
  return std::make_unique<PutSoupAndCheeseInBasket>();
}

}  // namespace fdb::sim::libero10
