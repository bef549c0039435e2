// One environment instance: an mjData over a shared Scene, the OSC controller, and the
// episode clock. One Env per worker thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/random.h"
#include "sim/controller.h"
#include "sim/environment.h"
#include "sim/failure.h"
#include "sim/init_states.h"
#include "sim/observation.h"
#include "sim/scene.h"
#include "sim/task.h"

namespace fdb::sim {

struct EnvConfig {
  int substeps = 0;         // physics steps per control step; 0: 1 / (ControlHz * timestep)
  int settle_steps = 10;    // LIBERO's no-op steps after reset, not counted as episode steps
  OscConfig osc;
};

// Everything an Env carries across control steps (for counterfactual forks): the whole mjData
// (qpos, qvel, act, ctrl, warm-start, time, ...), the controller's goal and the episode clock.
struct EnvSnapshot final : EnvState {
  DataPtr data;
  std::optional<OscController> controller;
  int step = 0;
  EpisodeState state;
  std::string instruction;
};

// The MuJoCo engine behind the seam (sim/environment.h).
class Env final : public Environment {
 public:
  explicit Env(const Scene& scene, EnvConfig config = {});
  std::string Engine() const override { return "mujoco"; }
  const Task& task() const override { return scene_.task(); }

  // Draws the episode's variant (EpisodeVariant), starts from stored initial state
  // `init_index` of the task (sim/init_states.h) or, for init_index < 0, past the stored count
  // or without a stored file, samples it from (seed, task); then lets the objects settle.
  void Reset(uint64_t seed, int init_index = -1) override;
  // the stored initial states of the task (null without a file); loaded once per Env
  const InitStates* init_states() const { return init_states_ ? &*init_states_ : nullptr; }
  // One control step: the action sets the pose goal, then `substeps` physics steps.
  void Step(const Action& action) override;
  // The same, appending every substep's ctrl vector to ctrl_log (benchmarks replay it).
  void Step(const Action& action, std::vector<double>* ctrl_log);
  Observation Observe() const override;
  // the task's goal for this episode's variant and state; Step advances the state first
  bool Success() const override;
  int variant() const override { return state_.variant; }
  const EpisodeState& episode_state() const { return state_; }
  const std::string& instruction() const override { return instruction_; }  // the episode's
  int step() const override { return step_; }
  const FailureView& failure_view() const override { return view_; }
  const mjModel* RenderModel() const override { return scene_.model(); }
  const mjData* RenderData() const override { return data_.get(); }

  // A copy of the state, and back: continuing after Restore(Snapshot()) gives the same bits as
  // continuing without it (mj_copyData copies every array, warm-start included).
  EnvSnapshot Snapshot() const;
  void Restore(const EnvSnapshot& s);
  std::unique_ptr<EnvState> Save() const override { return std::make_unique<EnvSnapshot>(Snapshot()); }
  void Load(const EnvState& s) override;                         // an EnvSnapshot of this scene
  std::string Difference(const EnvState& s) const override;  // StateDifference against it

  const Scene& scene() const { return scene_; }
  const mjModel* model() const { return scene_.model(); }
  const mjData* data() const { return data_.get(); }
  mjData* mutable_data() { return data_.get(); }
  OscController& controller() { return controller_; }

 private:
  void PhysicsStep(const Action& action, std::vector<double>* ctrl_log = nullptr);
  const Scene& scene_;
  EnvConfig config_;
  int substeps_;
  DataPtr data_;
  OscController controller_;
  int step_ = 0;
  EpisodeState state_;
  std::string instruction_;
  std::optional<InitStates> init_states_;
  MjFailureView view_;
};

// The first field (qpos, qvel, act, ctrl, qacc_warmstart, mocap, time) in which two states of
// the same model differ, or "" when they are byte-identical.
std::string StateDifference(const mjModel* m, const mjData* a, const mjData* b);

// The random stream Env::Reset samples an episode's initial state from.
core::Rng InitStateRng(const Task& task, uint64_t seed);

}  // namespace fdb::sim
