// VLABench add_condiment: "Add {condiment} to the dish". Three condiment bottles lie on their
// sides beside a pan on a stove (VLABench's stand upright; lying, a grasped bottle tips by
// turning the wrist a little); the variant draws the condiment. Goal: the bottle is tipped,
// its bottom at least 0.03 m above its top, while above the pan (its centre over the pan's
// footprint and higher than the pan's rim).
#include <cmath>

#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

constexpr double kPanHalf = 0.09;
constexpr double kTipped = 0.03;

class AddCondiment final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 8; }
  std::string Name() const override { return "add_condiment"; }
  std::string SceneFile() const override { return "scenes/vlabench/add_condiment.xml"; }
  std::vector<std::string> Targets() const override { return {"bbq_sauce", "ketchup", "salt"}; }
  std::string Instruction(int variant) const override {
    return "Add " + TargetName(variant) + " to the dish";
  }
  std::vector<std::string> Objects() const override {
    return {"bbq_sauce", "ketchup", "salt", "pan"};
  }
  std::vector<Placement> Placements() const override {
    return {{"pan", {-.03, .22, .03, .3}},
            {"bbq_sauce", {-.28, -.08, -.14, .05}},
            {"ketchup", {-.06, -.08, .06, .05}},
            {"salt", {.14, -.08, .28, .05}}};
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    const std::string b = Target(s.variant);
    const Eigen::Vector3d p = q.BodyPos(b), pan = q.BodyPos("pan");
    return q.SitePos(b + "_bottom").z() > q.SitePos(b + "_top").z() + kTipped &&
           std::abs(p.x() - pan.x()) < kPanHalf && std::abs(p.y() - pan.y()) < kPanHalf &&
           p.z() > pan.z() + 0.04;
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPour, Target(variant), "pan_center", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeAddCondiment() { return std::make_unique<AddCondiment>(); }

}  // namespace fdb::sim::vlabench
