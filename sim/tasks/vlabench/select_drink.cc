// VLABench select_drink: "Take out the {drink} from the fridge". Three drinks stand in an
// open fridge (door open; open at the top so a top-down grasp reaches in; at (+-0.1,
// 0.2-0.28), nearer than VLABench's 0.3-0.4 so the arm reaches the grasp); the variant draws
// the drink and the episode their order. Goal: the drink is no longer inside the fridge.
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

class SelectDrink final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 3; }
  std::string Name() const override { return "select_drink"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_drink.xml"; }
  std::vector<std::string> Targets() const override { return {"cola", "sprite", "orange_juice"}; }
  std::string Instruction(int variant) const override {
    return "Take out the " + TargetName(variant) + " from the fridge";
  }
  std::vector<std::string> Objects() const override {
    return {"cola", "sprite", "orange_juice", "fridge"};
  }
  std::vector<Placement> Placements() const override { return {{"fridge", {-.1, .2, .1, .28}}}; }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    PlaceInSlots(scene, d, rng, "fridge", Targets(),
                 {{-.1, -.01, .121}, {0, -.01, .121}, {.1, -.01, .121}});
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    return !InsideSite(q, q.BodyPos(Target(s.variant)), "fridge_inside");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kTakeOut, Target(variant), "fridge_inside", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectDrink() { return std::make_unique<SelectDrink>(); }

}  // namespace fdb::sim::vlabench
