// LIBERO-10 task 0 (living room 2): put both the alphabet soup and the tomato sauce in the
// basket. Regions and goal from shared/reference/libero10.md.
#include "sim/predicates.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutSoupAndSauceInBasket final : public Task {
 public:
  std::string Suite() const override { return "libero10"; }
  int Id() const override { return 0; }
  std::string Name() const override { return "put_soup_and_sauce_in_basket"; }
  std::string Instruction() const override {
    return "put both the alphabet soup and the tomato sauce in the basket";
  }
  std::string SceneFile() const override { return "scenes/libero10/living_room_2.xml"; }
  int MaxSteps() const override { return 520; }
  std::vector<std::string> Objects() const override {
    return {"alphabet_soup", "tomato_sauce", "basket",       "cream_cheese",
            "ketchup",       "milk",         "orange_juice", "butter"};
  }
  std::vector<Placement> Placements() const override {
    return {{"basket", {-.01, .25, .01, .27}},
            {"alphabet_soup", {-.125, -.175, -.075, -.125}},
            {"tomato_sauce", {-.125, .025, -.075, .075}},
            {"cream_cheese", {.075, -.225, .125, -.175}},
            {"ketchup", {-.275, -.175, -.225, -.125}},
            {"milk", {.025, -.125, .075, -.075}},
            {"orange_juice", {-.025, -.275, .025, -.225}},
            {"butter", {.025, .025, .075, .075}}};
  }
  bool Success(const SceneQuery& q) const override {
    return In(q, "alphabet_soup", "basket_contain") && In(q, "tomato_sauce", "basket_contain");
  }
  std::vector<Subgoal> Plan() const override {
    // side by side along x, so the open fingers (which spread along y) clear the first can
    return {{Skill::kPickPlace, "alphabet_soup", "basket_contain", "", {-0.035, 0, 0}},
            {Skill::kPickPlace, "tomato_sauce", "basket_contain", "", {0.035, 0, 0}}};
  }
};

}  // namespace

std::unique_ptr<Task> MakePutSoupAndSauceInBasket() {
  return std::make_unique<PutSoupAndSauceInBasket>();
}

}  // namespace fdb::sim::libero10
