// VLABench select_fruit: "Put the {fruit} into the plate". Four fruits and a plate on the
// table; the episode's variant draws the fruit. Goal (shared/reference/vlabench_and_robots.md):
// the fruit's xy inside the plate's footprint and 0 < dz < 0.1 above the plate.
#include <cmath>

#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

constexpr double kPlateHalf = 0.09;  // the plate's footprint half extent

class SelectFruit final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 0; }
  std::string Name() const override { return "select_fruit"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_fruit.xml"; }
  std::vector<std::string> Targets() const override {
    return {"apple", "banana", "orange", "pear"};
  }
  std::string Instruction(int variant) const override {
    return "Put the " + Target(variant) + " into the plate";
  }
  std::vector<std::string> Objects() const override {
    return {"apple", "banana", "orange", "pear", "plate"};
  }
  std::vector<Placement> Placements() const override {
    return {{"plate", {-.05, .2, .05, .28}},
            {"apple", {-.28, -.05, -.12, .1}},
            {"banana", {-.1, -.05, .1, .08}},
            {"orange", {.12, -.05, .28, .1}},
            {"pear", {-.28, .15, .28, .35}}};
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    const Eigen::Vector3d f = q.BodyPos(Target(s.variant)), p = q.BodyPos("plate");
    const double dz = f.z() - p.z();
    return std::abs(f.x() - p.x()) < kPlateHalf && std::abs(f.y() - p.y()) < kPlateHalf && dz > 0 &&
           dz < 0.1;
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPickPlace, Target(variant), "plate_contain", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectFruit() { return std::make_unique<SelectFruit>(); }

}  // namespace fdb::sim::vlabench
