// LIBERO-10 task 1 (living room 2, the layout of task 0): put both the cream cheese box and
// the butter in the basket.
#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutCheeseAndButterInBasket final : public Libero10Task {
 public:
  PutCheeseAndButterInBasket()
      : Libero10Task({
            .id = 1,
            .name = "put_cheese_and_butter_in_basket",
            .instruction = "put both the cream cheese box and the butter in the basket",
            .scene = "living_room_2.xml",
            .objects = {"cream_cheese", "butter", "basket", "alphabet_soup", "tomato_sauce",
                        "ketchup", "milk", "orange_juice"},
            .placements = LivingRoom2Placements(),
            // the boxes are long along x: side by side along y, the second released higher
            // so the open fingers pass over the first
            .plan = {{Skill::kPickPlace, "cream_cheese", "basket_contain", "", {0, -0.03, 0}},
                     {Skill::kPickPlace, "butter", "basket_contain", "", {0, 0.032, 0.012}}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return In(q, "cream_cheese", "basket_contain") && In(q, "butter", "basket_contain");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutCheeseAndButterInBasket() {
  return std::make_unique<PutCheeseAndButterInBasket>();
}

}  // namespace fdb::sim::libero10
