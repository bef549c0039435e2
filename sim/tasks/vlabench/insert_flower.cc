// VLABench insert_flower: "Insert the {flower} into the vase". Three flowers stand in a
// holder beside a vase; the variant draws the flower, the episode their order. Goal: the
// flower's stem end lies inside the vase.
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

class InsertFlower final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 9; }
  std::string Name() const override { return "insert_flower"; }
  std::string SceneFile() const override { return "scenes/vlabench/insert_flower.xml"; }
  std::vector<std::string> Targets() const override { return {"rose", "tulip", "chrysanthemum"}; }
  std::string Instruction(int variant) const override {
    return "Insert the " + TargetName(variant) + " into the vase";
  }
  std::vector<std::string> Objects() const override {
    return {"rose", "tulip", "chrysanthemum", "vase", "flower_holder"};
  }
  std::vector<Placement> Placements() const override {
    return {{"flower_holder", {-.17, -.02, -.12, .04}}, {"vase", {.12, .15, .2, .25}}};
  }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    PlaceInSlots(scene, d, rng, "flower_holder", Targets(),
                 {{-.1, 0, .121}, {0, 0, .121}, {.1, 0, .121}});
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    return InsideSite(q, q.SitePos(Target(s.variant) + "_bottom"), "vase_opening", 0.005);
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kInsert, Target(variant), "vase_opening", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeInsertFlower() { return std::make_unique<InsertFlower>(); }

}  // namespace fdb::sim::vlabench
