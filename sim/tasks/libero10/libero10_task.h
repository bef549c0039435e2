// What every LIBERO-10 task shares: the suite name, the 520-step cap, 20 Hz control. A task
// file fills a Spec (scene, instruction, objects and their initial regions, plan) and
// writes its goal.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sim/task.h"

namespace fdb::sim::libero10 {

// A fixture joint's value drawn uniformly in [lo, hi] (LIBERO's initial fixture states).
void SetJointUniform(const Scene& scene, mjData* d, const std::string& joint, double lo, double hi,
                     core::Rng& rng);

// grasp point of the LIBERO mugs (assets/objects/libero/*_mug.xml): the +y wall, near the rim
inline constexpr std::array<double, 3> kMugRim = {0.0, 0.037, 0.038};

// grasp point of the black bowl: its -y wall (the side away from the cabinet), mid-height
inline constexpr std::array<double, 3> kBowlRim = {0.0, -0.049, 0.0};
// grasp point of the moka pots: the top of the body, below the lid
inline constexpr std::array<double, 3> kMokaPotTop = {0.0, 0.0, 0.03};
// the stove knob counts as on from 0.5 rad; the expert pushes it past this
inline constexpr double kKnobOn = 0.8;

struct Spec {
  int id = 0;
  std::string name, instruction, scene;  // scene relative to assets/
  std::vector<std::string> objects;      // perceived objects, in order
  std::vector<Placement> placements;     // every free body and its initial region
  std::vector<FixturePlacement> fixtures;
  std::vector<Subgoal> plan;
  std::vector<std::string> observed_sites, observed_joints;
};

class Libero10Task : public Task {
 public:
  explicit Libero10Task(Spec spec) : spec_(std::move(spec)) {}
  std::string Suite() const override { return "libero10"; }
  int Id() const override { return spec_.id; }
  std::string Name() const override { return spec_.name; }
  std::string Instruction() const override { return spec_.instruction; }
  std::string SceneFile() const override { return "scenes/libero10/" + spec_.scene; }
  int MaxSteps() const override { return 520; }
  std::vector<std::string> Objects() const override { return spec_.objects; }
  std::vector<Placement> Placements() const override { return spec_.placements; }
  std::vector<FixturePlacement> Fixtures() const override { return spec_.fixtures; }
  std::vector<Subgoal> Plan() const override { return spec_.plan; }
  std::vector<std::string> ObservedSites() const override { return spec_.observed_sites; }
  std::vector<std::string> ObservedJoints() const override { return spec_.observed_joints; }

 private:
  Spec spec_;
};

}  // namespace fdb::sim::libero10
