// The engine seam (issue 17): one episode's simulated world, whichever physics engine steps it.
// The rollout loop (bench::EpisodeStepper), collection, demonstrations, rendering, video and the
// failure tracker talk to this interface; sim::Env implements it on MuJoCo (the Panda scenes)
// and sim::bullet::XArmEnv on Bullet (the xArm 6). Tasks, predicates (over SceneQuery), plans
// and skills, policies (over Observation) and the failure tracker (over FailureView) are
// written once, for both.
//
// Rendering goes through MuJoCo's renderer on both engines: RenderModel() / RenderData() are a
// MuJoCo model and a state to draw the world from (the scene itself, or a drawing twin whose
// bodies follow the other engine's), with the cameras of sim::ObservationCameras().
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/failure.h"
#include "sim/observation.h"
#include "sim/task.h"

namespace fdb::sim {

// A copy of an environment's whole state, engine-specific (counterfactual forks).
struct EnvState {
  virtual ~EnvState() = default;
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual std::string Engine() const = 0;  // "mujoco", "bullet"
  virtual const Task& task() const = 0;
  // Draws the episode's variant and starts it from stored initial state `init_index` of the
  // task, or, for init_index < 0 or without stored states, samples the start from (seed, task).
  virtual void Reset(uint64_t seed, int init_index = -1) = 0;
  // One control step of the 7-D delta end-effector action.
  virtual void Step(const Action& action) = 0;
  virtual Observation Observe() const = 0;
  virtual bool Success() const = 0;  // the task's goal for this episode's variant and state
  virtual int variant() const = 0;
  virtual const std::string& instruction() const = 0;  // the episode's
  virtual int step() const = 0;  // control steps since Reset
  bool Done() const { return step() >= task().MaxSteps(); }
  // the current state as the failure tracker reads it (valid until the next Reset)
  virtual const FailureView& failure_view() const = 0;
  // a MuJoCo model and its state for drawing the current world (valid until the next Reset)
  virtual const mjModel* RenderModel() const = 0;
  virtual const mjData* RenderData() const = 0;
  // A copy of the whole state, and back into an environment of the same task: continuing
  // after Load(*Save()) gives the same bits as continuing without it. MuJoCo copies its mjData;
  // Bullet, whose restored worlds do not continue bit for bit, keeps the episode's start and
  // executed actions and Load replays them into a fresh world (its worlds are deterministic).
  virtual std::unique_ptr<EnvState> Save() const = 0;
  virtual void Load(const EnvState& state) = 0;
  // the first quantity in which the current state differs from `state`, "" when byte-identical
  virtual std::string Difference(const EnvState& state) const = 0;
};

}  // namespace fdb::sim
