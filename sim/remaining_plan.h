// An episode's task with only the subgoals from `first` on: what an expert taking over mid-
// episode still has to do (the closed loop's operator, and the hand-off demonstrations of
// `fdbench demos --handoff-policy`). The count of subgoals already done comes from the
// failure tracker (FailureTracker::AchievedPrefix); everything else forwards to `task`, which
// must outlive it.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "sim/task.h"

namespace fdb::sim {

class RemainingPlanTask final : public Task {
 public:
  RemainingPlanTask(const Task& task, int first) : task_(task) {
    const std::vector<Subgoal> plan = task.Plan();
    plan_.assign(plan.begin() + static_cast<std::ptrdiff_t>(std::min<size_t>(size_t(std::max(first, 0)), plan.size())),
                 plan.end());
  }
  std::string Suite() const override { return task_.Suite(); }
  int Id() const override { return task_.Id(); }
  std::string Name() const override { return task_.Name(); }
  std::string Instruction() const override { return task_.Instruction(); }
  std::string SceneFile() const override { return task_.SceneFile(); }
  std::string SceneXml() const override { return task_.SceneXml(); }
  std::string Engine() const override { return task_.Engine(); }
  int MaxSteps() const override { return task_.MaxSteps(); }
  int ControlHz() const override { return task_.ControlHz(); }
  std::array<double, 7> HomeJoints() const override { return task_.HomeJoints(); }
  std::vector<std::string> Objects() const override { return task_.Objects(); }
  std::vector<Placement> Placements() const override { return task_.Placements(); }
  std::vector<FixturePlacement> Fixtures() const override { return task_.Fixtures(); }
  bool Success(const SceneQuery& q) const override { return task_.Success(q); }
  std::vector<Subgoal> Plan() const override { return plan_; }
  std::vector<std::string> ObservedSites() const override { return task_.ObservedSites(); }
  std::vector<std::string> ObservedJoints() const override { return task_.ObservedJoints(); }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    task_.InitFixtures(scene, d, rng);
  }

 private:
  const Task& task_;
  std::vector<Subgoal> plan_;
};

}  // namespace fdb::sim
