// An episode's task with only the subgoals from `first` on: what an expert taking over mid-
// episode still has to do (the closed loop's operator, and the hand-off demonstrations of
// `fdbench demos --handoff-policy`). The count of subgoals already done comes from the
// failure tracker (FailureTracker::AchievedPrefix); everything else forwards to `task`, which
// must outlive it (sim/task.h's ForwardingTask).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "sim/task.h"

namespace fdb::sim {

class RemainingPlanTask final : public ForwardingTask {
 public:
  RemainingPlanTask(const Task& task, int first) : ForwardingTask(task) {
    const std::vector<Subgoal> plan = task.Plan();
    plan_.assign(plan.begin() + static_cast<std::ptrdiff_t>(std::min<size_t>(size_t(std::max(first, 0)), plan.size())),
                 plan.end());
  }
  // the remaining subgoals of the plan `task` answers with (a VariantTask: its variant's)
  std::vector<Subgoal> Plan() const override { return plan_; }
  std::vector<Subgoal> Plan(int) const override { return plan_; }

 private:
  std::vector<Subgoal> plan_;
};

}  // namespace fdb::sim
