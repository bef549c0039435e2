// VLABench select_chemistry_tube: "Take out the {X} solution". Four test tubes stand in the
// holes of a rack; the variant draws the solution and the episode the tubes' order. Goal: the
// tube is no longer inside the stand.
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

class SelectChemistryTube final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 4; }
  std::string Name() const override { return "select_chemistry_tube"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_chemistry_tube.xml"; }
  std::vector<std::string> Targets() const override {
    return {"copper_sulfate", "potassium_permanganate", "ferric_chloride", "nickel_chloride"};
  }
  std::string Instruction(int variant) const override {
    return "Take out the " + TargetName(variant) + " solution";
  }
  std::vector<std::string> Objects() const override {
    return {"copper_sulfate", "potassium_permanganate", "ferric_chloride", "nickel_chloride",
            "tube_stand"};
  }
  std::vector<Placement> Placements() const override {
    return {{"tube_stand", {-.05, .1, .05, .18}}};
  }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    PlaceInSlots(scene, d, rng, "tube_stand", Targets(),
                 {{-.135, 0, .086}, {-.045, 0, .086}, {.045, 0, .086}, {.135, 0, .086}});
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    return !InsideSite(q, q.BodyPos(Target(s.variant)), "tube_stand_inside");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kTakeOut, Target(variant), "tube_stand_inside", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectChemistryTube() { return std::make_unique<SelectChemistryTube>(); }

}  // namespace fdb::sim::vlabench
