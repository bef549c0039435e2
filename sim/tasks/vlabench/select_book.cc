// VLABench select_book: "Please take the book {name}". Three books stand upright in a low
// bookshelf (open at the top, the shelf at (+-0.1, 0.22-0.3) so the arm reaches the far
// slots); the variant draws the book and the episode draws their order. Goal: the named book
// is no longer inside the shelf (its origin out of the shelf's interior box).
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

class SelectBook final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 2; }
  std::string Name() const override { return "select_book"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_book.xml"; }
  std::vector<std::string> Targets() const override { return {"hamlet", "moby_dick", "ulysses"}; }
  std::string TargetName(int variant) const override {
    return std::vector<std::string>{"Hamlet", "Moby Dick", "Ulysses"}[variant];
  }
  std::string Instruction(int variant) const override {
    return "Please take the book " + TargetName(variant);
  }
  std::vector<std::string> Objects() const override {
    return {"hamlet", "moby_dick", "ulysses", "bookshelf"};
  }
  std::vector<Placement> Placements() const override { return {{"bookshelf", {-.1, .22, .1, .3}}}; }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    PlaceInSlots(scene, d, rng, "bookshelf", Targets(),
                 {{-.09, 0, .096}, {0, 0, .096}, {.09, 0, .096}});
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    return !InsideSite(q, q.BodyPos(Target(s.variant)), "bookshelf_inside");
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kTakeOut, Target(variant), "bookshelf_inside", ""}};
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectBook() { return std::make_unique<SelectBook>(); }

}  // namespace fdb::sim::vlabench
