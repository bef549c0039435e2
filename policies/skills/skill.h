// Skills of the scripted expert: one controller per sim::Skill, each a small state machine
// over phases that turns observations into LIBERO-style delta actions. ScriptedPolicy runs
// the task's plan through them; the stochastic stand-ins of issue 3 perturb what they see
// and do.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "sim/controller.h"
#include "sim/observation.h"
#include "sim/task.h"

namespace fdb::policies {

inline constexpr int kMaxPhases = 10;  // phases of any one skill, for the embedding's one-hot

// What every skill shares: the gripper orientation to keep and where the subgoal sits in
// the plan (successive placements into one container are spread out).
struct SkillContext {
  Eigen::Matrix3d home_rot = Eigen::Matrix3d::Identity();
  int subgoal_index = 0;
};

class SkillController {
 public:
  virtual ~SkillController() = default;
  // Starts the skill for one subgoal.
  virtual void Start(const sim::Subgoal& goal, const SkillContext& context) = 0;
  // The action for this step; advances the skill's phase.
  virtual sim::Action Act(const sim::Observation& obs) = 0;
  virtual bool Done() const = 0;
  virtual int Phase() const = 0;  // in [0, NumPhases())
  virtual int NumPhases() const = 0;
  virtual const char* PhaseName() const = 0;
};

// The skill registry: throws fdb::Error for a skill no controller implements yet.
std::unique_ptr<SkillController> MakeSkill(sim::Skill skill);
// The controller for one subgoal: MakeSkill(goal.skill), except a pick-place through a front
// opening (sim::Approach::kFront) and a close about a pivot (a hinged door), which have their
// own controllers.
std::unique_ptr<SkillController> MakeSkill(const sim::Subgoal& goal);

// A proportional move of the tool-centre point toward `target` with orientation `rot`:
// translation scaled as a whole (its direction is kept when clipped to [-1, 1]), rotation
// clipped per axis, gripper in [-1, 1].
sim::Action MoveToward(const sim::Observation& obs, const Eigen::Vector3d& target,
                       const Eigen::Matrix3d& rot, double gripper, double gain = 1.0);

}  // namespace fdb::policies
