// Simulator-observed failure onset (issue 3): a tracker stepped alongside an episode that
// watches the physics for the first irreversible event of a failed episode. It is generic
// over tasks: what it watches comes from the scene's movable bodies (Task::Placements), the
// plan's objects, target sites and joints, and the robot's bodies. Events, in the order the
// checks run each step:
//   wrong-object   an object no subgoal names is lifted 3 cm while the hand touches it
//   drop           a lifted plan object loses the hand while in the air, away from every
//                  target site its subgoals name
//   collision      the robot presses a non-plan object or fixture with more than
//                  collision_force newtons, or an object not in the hand is knocked over
//                  (tilted past 45 degrees) or a non-plan object is shoved 10 cm
//   goal-violation a pick-place / insert object that rested in its target region leaves it,
//                  or an articulated fixture that reached its subgoal's joint value goes back
// The onset of a failure is the first such event; failing none, stuck (the hand stayed
// within 2 cm for the last 40+ steps: the start of that still period) or other (the last
// step a plan object or fixture joint moved). Successes have no onset.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/episode.h"
#include "sim/scene.h"
#include "sim/task.h"

namespace fdb::sim {

struct FailureTrackerConfig {
  double lift = 0.03;             // m above the initial height that counts as lifted
  double collision_force = 80.0;  // N, robot against a non-plan body
  double tilt = 0.785;            // rad, knocked over
  double shove = 0.10;            // m, a non-plan object pushed this far
  double goal_margin = 0.02;      // m outside the target region that counts as leaving it
  int still_steps = 40;           // final steps the hand barely moves: stuck
  double still_radius = 0.02;     // m
};

struct FailureEvent {
  int step = 0;
  core::FailureType type = core::FailureType::kOther;
  std::string detail;  // e.g. the body involved
};

class FailureTracker {
 public:
  // `plan` is the episode's plan (Task::Plan(variant)).
  FailureTracker(const Scene& scene, const std::vector<Subgoal>& plan,
                 FailureTrackerConfig config = {});
  // Records the initial state (after Env::Reset).
  void Start(const mjData* d);
  // Watches the state after control step `step` (0-based).
  void Update(const mjData* d, int step);
  // The first irreversible event seen (nullopt before any); then the fallback for a failed
  // episode of `length` steps. Never nullopt for a failure with length > 0.
  std::optional<FailureEvent> First() const { return first_; }
  // Every event seen, each (type, detail) once at its first step, in order (First() leads).
  const std::vector<FailureEvent>& Events() const { return events_; }
  // How many leading subgoals of `plan` (the one given to the constructor) are achieved now:
  // pick-place / insert objects resting in their target, fixture joints past their goal.
  // Skills this tracker cannot judge (press, pour, ...) end the count.
  int AchievedPrefix(const std::vector<Subgoal>& plan) const;
  std::optional<FailureEvent> Onset(bool success, int length) const;

 private:
  struct Watched {
    int body = -1;
    std::string name;
    bool in_plan = false;
    std::vector<int> goal_sites;     // pick-place / insert targets: regions to rest in
    std::vector<int> near_sites;     // every target site of its subgoals
    Eigen::Vector3d init_pos = Eigen::Vector3d::Zero();
    Eigen::Quaterniond init_quat = Eigen::Quaterniond::Identity();
    bool lifted = false;             // held and lifted at the previous step
    int in_goal_steps = 0;
    bool achieved = false;
    Eigen::Vector3d last_pos = Eigen::Vector3d::Zero();
  };
  struct WatchedJoint {
    int qpos = -1;
    double goal = 0, sign = 1, last = 0;
    bool achieved = false;
  };
  void Record(int step, core::FailureType type, const std::string& detail);
  bool InSite(const Eigen::Vector3d& p, int site, double margin, const mjData* d) const;

  const Scene& scene_;
  FailureTrackerConfig config_;
  std::vector<Watched> objects_;
  std::vector<WatchedJoint> joints_;
  std::vector<char> robot_, hand_;  // per body
  std::vector<int> watched_of_body_;
  std::vector<Eigen::Vector3d> ee_;  // hand position after each step
  int last_plan_motion_ = 0;
  std::optional<FailureEvent> first_;
  std::vector<FailureEvent> events_;
};

}  // namespace fdb::sim
