// VLABench select_mahjong: "Pick up the mahjong of {value} {type}". Six tiles lie face up
// in a row, 0.07 m apart, in front of a placemat; the variant draws the tile, the episode the
// row's position and order. Goal: the tile lies on the placemat (inside its footprint, less
// than 0.04 m above it and touching it).
#include <cmath>

#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

constexpr double kMatHalf = 0.1;
constexpr double kSpacing = 0.07;

class SelectMahjong final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 6; }
  std::string Name() const override { return "select_mahjong"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_mahjong.xml"; }
  std::vector<std::string> Targets() const override {
    return {"three_bamboo", "seven_character", "five_dot", "north_wind", "one_bamboo", "two_dot"};
  }
  std::string Instruction(int variant) const override {
    return "Pick up the mahjong of " + TargetName(variant);
  }
  std::vector<std::string> Objects() const override {
    std::vector<std::string> o = Targets();
    o.push_back("placemat");
    return o;
  }
  std::vector<Placement> Placements() const override {
    return {{"placemat", {-.08, .22, .08, .28}}};
  }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    // the row's slots relative to the mat: it lies 0.2-0.27 m in front of it
    const double x0 = rng.Uniform(-.2, -.15), y = rng.Uniform(-.27, -.2);
    std::vector<Eigen::Vector3d> slots;
    for (int i = 0; i < 6; ++i) slots.emplace_back(x0 + kSpacing * i, y, 0.011);
    const mjModel* m = scene.model();
    // the mat's x is not the row's: subtract it so the row stays centred on the table
    const double mat_x = d->qpos[m->jnt_qposadr[m->body_jntadr[scene.body("placemat")]]];
    for (Eigen::Vector3d& s : slots) s.x() -= mat_x;
    PlaceInSlots(scene, d, rng, "placemat", Targets(), slots);
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    const std::string tile = Target(s.variant);
    const Eigen::Vector3d t = q.BodyPos(tile), p = q.BodyPos("placemat");
    const double dz = t.z() - p.z();
    return std::abs(t.x() - p.x()) < kMatHalf && std::abs(t.y() - p.y()) < kMatHalf && dz > 0 &&
           dz < 0.04 && q.InContact(tile, "placemat");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPickPlace, Target(variant), "placemat_region", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectMahjong() { return std::make_unique<SelectMahjong>(); }

}  // namespace fdb::sim::vlabench
