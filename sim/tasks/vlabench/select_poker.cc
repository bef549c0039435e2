// VLABench select_poker: "Please pick the poker {rank} of {suit}". Three cards stand in the
// slots of a card stand; the variant draws the card and the episode their order. Goal: the
// robot touches the card (contacts are resolved per kinematic tree, so any robot geom counts;
// lifted, only the fingers do) and the card's centre is at z >= 0.9 (VLABench's height: our
// table top is at 0.78 as in VLABench, so 0.12 m above it; the card starts at 0.835).
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

constexpr double kLiftedZ = 0.9;

class SelectPoker final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 5; }
  std::string Name() const override { return "select_poker"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_poker.xml"; }
  int MaxSteps() const override { return 100; }
  std::vector<std::string> Targets() const override {
    return {"ace_of_spades", "king_of_hearts", "seven_of_clubs"};
  }
  std::string Instruction(int variant) const override {
    return "Please pick the poker " + TargetName(variant);
  }
  std::vector<std::string> Objects() const override {
    return {"ace_of_spades", "king_of_hearts", "seven_of_clubs", "card_stand"};
  }
  std::vector<Placement> Placements() const override {
    return {{"card_stand", {-.05, .1, .05, .18}}};
  }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    PlaceInSlots(scene, d, rng, "card_stand", Targets(),
                 {{-.12, 0, .056}, {0, 0, .056}, {.12, 0, .056}});
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    const std::string card = Target(s.variant);
    return q.BodyPos(card).z() >= kLiftedZ && q.InContact(card, "link0");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPickUp, Target(variant), "card_stand_top", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectPoker() { return std::make_unique<SelectPoker>(); }

}  // namespace fdb::sim::vlabench
