// Task: one MJCF scene plus one source file (DESIGN.md, Task): name, instruction, initial-state
// sampler, success predicate and the plan a scripted expert follows. Registries per suite are
// plain lists (sim/tasks/<suite>/registry.cc).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "sim/scene.h"

namespace fdb::sim {

// What must happen, in the vocabulary of skills a scripted expert knows.
enum class Skill {
  kPickPlace,  // move `object` into / onto the region site `target`
  kOpen,       // open the articulated fixture `joint` by its handle site `target`
  kClose,      // close it
  kTurnOn,     // turn the knob `joint` (handle site `target`)
  kPress,      // press the button body `object` (its top site `target`)
  kPour,       // tip the grasped `object` over the region site `target`
  kInsert,     // put `object` into the opening site `target`
  kTakeOut,    // pull `object` out of its container, clear of the region site `target`
  kPickUp,     // grasp `object` and lift it
};
inline constexpr int kNumSkills = 9;
const char* SkillName(Skill s);

// How a pick-place reaches its target: from above (every container open at the top), or
// through the front opening of a box with a roof (a microwave), the hand pitched forward.
enum class Approach {
  kTop,    // top-down grasp at grasp_offset, carried above the target and lowered into it
  kFront,  // the gripper pitched forward, pointing from grasp_offset (a mug's handle) toward
           // the object's origin, slid into the target along the target site's +y axis
           // (turned by yaw)
};

struct Subgoal {
  Skill skill = Skill::kPickPlace;
  std::string object;  // body to move or press
  std::string target;  // site: the region, handle or opening the skill aims at
  std::string joint;   // articulated fixture's joint (open / close / turn), else empty
  // pick-place: where in the target to put the object, relative to the target site (metres,
  // world axes), so objects sharing one container go to different spots. Push skills (turn
  // on, close): the displacement to push the target point by.
  std::array<double, 3> place_offset{0.0, 0.0, 0.0};
  // where to grasp, relative to the object's origin (world axes): a mug by its rim
  std::array<double, 3> grasp_offset{0.0, 0.0, 0.0};
  // gripper rotation about world z for this skill (pi/2: fingers close along x); a front
  // pick-place: the way in, turned about z from the target site's +y
  double yaw = 0.0;
  double joint_goal = 0.0;  // push skills: done once `joint` has passed this value
  Approach approach = Approach::kTop;  // pick-place only
  // close: the site on the axis a hinged door turns about; the pusher then follows the
  // door's arc, pushing `target` (a site in the door's frame: x along the door away from
  // the axis, -y out of the face to push). Empty: a straight push by place_offset.
  std::string pivot;
  // pick-place: steps to hold the object still at the release point before opening, lowering
  // to it at half speed (a stack, where a release while the tool still moves drops the cube
  // off-centre and it tips). 0: lower at full speed and release on arrival.
  int settle = 0;
};

// An axis-aligned initial region (xmin, ymin, xmax, ymax), relative to the workspace origin.
struct Region {
  double xmin, ymin, xmax, ymax;
};

// What one episode of a task carries across control steps, owned by sim::Env (tasks are
// shared read-only across threads): the variant drawn from the seed and task-defined
// counters (e.g. how many consecutive steps a button has been held down).
struct EpisodeState {
  int variant = 0;
  std::array<int, 4> counters{};
};

// A fixture (a body without a free joint) and where the scene puts it: the centre of its
// region on the table top, turned by yaw; fixed for every episode of the task.
struct FixturePlacement {
  std::string body;
  Region region;
  double yaw = 0.0;
};

// A movable object and where its initial position is sampled.
struct Placement {
  std::string body;
  Region region;
  double yaw = 0.0;         // the object's class rotation about z
  double half_height = 0;   // origin height above the table when resting
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string Suite() const = 0;
  virtual int Id() const = 0;  // index in the suite's registry
  virtual std::string Name() const = 0;
  virtual std::string Instruction() const = 0;
  virtual std::string SceneFile() const = 0;  // relative to assets/
  // a scene written as data: its MJCF text, generated in code (SceneFile() then only names it
  // in messages); empty for a scene file
  virtual std::string SceneXml() const { return ""; }
  // the physics engine its scene is built for (sim/environment.h): "mujoco" or "bullet"
  virtual std::string Engine() const { return "mujoco"; }
  virtual int MaxSteps() const = 0;
  virtual int ControlHz() const { return 20; }
  // the arm's joint configuration at reset (LIBERO's by default)
  virtual std::array<double, 7> HomeJoints() const { return kLiberoHome; }
  // objects whose poses a policy perceives, in a fixed order
  virtual std::vector<std::string> Objects() const = 0;
  // every movable body of the scene and its initial region
  virtual std::vector<Placement> Placements() const = 0;
  // the scene's fixtures and where they stand
  virtual std::vector<FixturePlacement> Fixtures() const { return {}; }
  virtual bool Success(const SceneQuery& q) const = 0;
  virtual std::vector<Subgoal> Plan() const = 0;
  // sites and joints a policy perceives besides the objects (handles, fixture states);
  // every Plan() target site is observed without being listed here
  virtual std::vector<std::string> ObservedSites() const { return {}; }
  virtual std::vector<std::string> ObservedJoints() const { return {}; }
  // called after the placements are sampled, to set fixture joints (drawer open, ...)
  virtual void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const {
    (void)scene, (void)d, (void)rng;
  }

  // Per-episode variants (VLABench draws the target object and its instruction per episode):
  // Env::Reset draws variant = Rng(seed, "variant/<suite>/<name>") % NumVariants(). The
  // variant overloads default to the variant-free members.
  virtual int NumVariants() const { return 1; }
  virtual std::string Instruction(int variant) const {
    (void)variant;
    return Instruction();
  }
  virtual std::vector<Subgoal> Plan(int variant) const {
    (void)variant;
    return Plan();
  }
  // called by Env after every control step, before Success, to advance `state`'s counters
  virtual void Update(const SceneQuery& q, EpisodeState* state) const { (void)q, (void)state; }
  virtual bool Success(const SceneQuery& q, const EpisodeState& state) const {
    (void)state;
    return Success(q);
  }
};

// A task that answers as another does: every member forwards to `task`, which must outlive
// it. The wrappers of one episode (VariantTask here, sim/remaining_plan.h's RemainingPlanTask)
// override only what they change, so a member added to Task is forwarded in one place.
class ForwardingTask : public Task {
 public:
  explicit ForwardingTask(const Task& task) : task_(task) {}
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
  std::vector<Subgoal> Plan() const override { return task_.Plan(); }
  std::vector<std::string> ObservedSites() const override { return task_.ObservedSites(); }
  std::vector<std::string> ObservedJoints() const override { return task_.ObservedJoints(); }
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    task_.InitFixtures(scene, d, rng);
  }
  int NumVariants() const override { return task_.NumVariants(); }
  std::string Instruction(int variant) const override { return task_.Instruction(variant); }
  std::vector<Subgoal> Plan(int variant) const override { return task_.Plan(variant); }
  void Update(const SceneQuery& q, EpisodeState* state) const override { task_.Update(q, state); }
  bool Success(const SceneQuery& q, const EpisodeState& state) const override { return task_.Success(q, state); }

 protected:
  const Task& task_;
};

// A task seen through one episode's variant: Instruction(), Plan() and Success(q) answer for
// `variant`, everything else forwards. Policies are Reset with it, so a scripted expert
// follows the episode's plan. `task` must outlive it.
class VariantTask final : public ForwardingTask {
 public:
  VariantTask(const Task& task, int variant) : ForwardingTask(task), variant_(variant) {}
  // one variant: the variant overloads answer for it whatever they are asked
  int NumVariants() const override { return 1; }
  std::string Instruction() const override { return task_.Instruction(variant_); }
  std::string Instruction(int) const override { return Instruction(); }
  std::vector<Subgoal> Plan() const override { return task_.Plan(variant_); }
  std::vector<Subgoal> Plan(int) const override { return Plan(); }
  bool Success(const SceneQuery& q) const override { return Success(q, EpisodeState{}); }
  bool Success(const SceneQuery& q, const EpisodeState& state) const override {
    EpisodeState s = state;
    s.variant = variant_;
    return task_.Success(q, s);
  }
  int variant() const { return variant_; }

 private:
  int variant_;
};

// The variant an episode of `task` with this seed runs (0 for single-variant tasks).
int EpisodeVariant(const Task& task, uint64_t seed);

// Samples every placement of the task uniformly in its region (rejecting overlaps of the
// objects' footprints) and resets the robot to LIBERO's home pose. Deterministic in rng.
void SampleInitialState(const Scene& scene, mjData* d, core::Rng& rng);

}  // namespace fdb::sim
