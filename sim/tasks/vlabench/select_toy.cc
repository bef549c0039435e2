// VLABench select_toy: "Put the {toy} into the gift box". Three figurines and an open gift
// box; the variant draws the toy. Goal: the toy's origin inside the box's interior (its
// keypoint bounding box in VLABench).
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

class SelectToy final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 1; }
  std::string Name() const override { return "select_toy"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_toy.xml"; }
  std::vector<std::string> Targets() const override { return {"dinosaur", "robot", "duck"}; }
  std::string Instruction(int variant) const override {
    return "Put the " + TargetName(variant) + " into the gift box";
  }
  std::vector<std::string> Objects() const override {
    return {"dinosaur", "robot", "duck", "giftbox"};
  }
  std::vector<Placement> Placements() const override {
    return {{"giftbox", {-.05, .2, .05, .28}},
            {"dinosaur", {-.28, -.05, -.12, .1}},
            {"robot", {-.08, -.05, .08, .06}},
            {"duck", {.12, -.05, .28, .1}}};
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    return InsideSite(q, q.BodyPos(Target(s.variant)), "giftbox_contain");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPickPlace, Target(variant), "giftbox_contain", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectToy() { return std::make_unique<SelectToy>(); }

}  // namespace fdb::sim::vlabench
