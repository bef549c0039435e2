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

struct Subgoal {
  Skill skill = Skill::kPickPlace;
  std::string object;  // body to move or press
  std::string target;  // site: the region, handle or opening the skill aims at
  std::string joint;   // articulated fixture's joint (open / close / turn), else empty
};

// An axis-aligned initial region (xmin, ymin, xmax, ymax), relative to the workspace origin.
struct Region {
  double xmin, ymin, xmax, ymax;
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
  virtual int MaxSteps() const = 0;
  virtual int ControlHz() const { return 20; }
  // the arm's joint configuration at reset (LIBERO's by default)
  virtual std::array<double, 7> HomeJoints() const { return kLiberoHome; }
  // objects whose poses a policy perceives, in a fixed order
  virtual std::vector<std::string> Objects() const = 0;
  // every movable body of the scene and its initial region
  virtual std::vector<Placement> Placements() const = 0;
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
};

// Samples every placement of the task uniformly in its region (rejecting overlaps of the
// objects' footprints) and resets the robot to LIBERO's home pose. Deterministic in rng.
void SampleInitialState(const Scene& scene, mjData* d, core::Rng& rng);

}  // namespace fdb::sim
