// What the VLABench primitive tasks share (shared/reference/vlabench_and_robots.md): the
// suite name, 10 Hz control, VLABench's home joints, a per-episode target drawn from a list
// of candidates (the task's variants), and the geometric tests their goals use.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sim/task.h"

namespace fdb::sim::vlabench {

// VLABench's default arm configuration: the gripper above the table, pointing down.
inline constexpr std::array<double, 7> kVlaHome = {0, -1.04, 0, -2.56, 0, 1.55, -2.32};

// A task whose variant v selects the candidate target Targets()[v]. The variant-free members
// answer for variant 0.
class VlaTask : public Task {
 public:
  using Task::Instruction;
  using Task::Plan;
  using Task::Success;
  std::string Suite() const override { return "vlabench"; }
  int ControlHz() const override { return 10; }
  int MaxSteps() const override { return 200; }
  std::array<double, 7> HomeJoints() const override { return kVlaHome; }
  int NumVariants() const override { return static_cast<int>(Targets().size()); }
  std::string Instruction() const override { return Instruction(0); }
  std::vector<Subgoal> Plan() const override { return Plan(0); }
  bool Success(const SceneQuery& q) const override { return Success(q, EpisodeState()); }

  // the candidate target bodies, one per variant
  virtual std::vector<std::string> Targets() const = 0;
  std::string Target(int variant) const;  // FDB_CHECKs the range
  // how the instruction names the target (its body name, spoken, by default)
  virtual std::string TargetName(int variant) const;
};

// p inside the (possibly rotated) box of `site`, the box grown by `margin` on every side.
bool InsideSite(const SceneQuery& q, const Eigen::Vector3d& p, const std::string& site,
                double margin = 0.0);

// Puts `bodies` into the slots of `holder` (offsets from the holder's origin, world axes) in
// an order drawn from rng; the holder must already be placed.
void PlaceInSlots(const Scene& scene, mjData* d, core::Rng& rng, const std::string& holder,
                  const std::vector<std::string>& bodies,
                  const std::vector<Eigen::Vector3d>& slots);

// A candidate's display name: the body name with underscores as spaces.
std::string Spoken(const std::string& body);

}  // namespace fdb::sim::vlabench
