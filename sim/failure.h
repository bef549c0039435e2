// Simulator-observed failure onset (issue 3): a tracker stepped alongside an episode that
// watches the physics for the first irreversible event of a failed episode. It is generic
// over tasks and over engines: what it watches comes from the scene's movable bodies
// (Task::Placements), the plan's objects, target sites and joints, and the robot's bodies, all
// read through a FailureView (MuJoCo's below, Bullet's in sim/bullet/). Events, in the order the
// checks run each step:
//   wrong-object   an object no subgoal names is lifted 3 cm while the hand touches it
//   drop           a lifted plan object loses the hand while in the air, away from every
//                  target site its subgoals name
//   collision      the robot presses a non-plan object or fixture with more than
//                  collision_force newtons, or an object not in the hand is knocked over
//                  (tilted past 45 degrees) or a non-plan object is shoved 10 cm
//   goal-violation a pick-place / insert object that rested in its target region leaves it,
//                  or an articulated fixture that reached its subgoal's joint value goes back
// The onset of a failure is the first such event, unless the hand idled before it:
//   stuck          a stretch of idle_steps (100) steps in which the hand stays within
//                  hover_radius (8 cm) of where the stretch began, from the last progress
//                  before the event on, ended before the event: from the first such stretch's
//                  start. A policy that sets the moka pot on the stove, idles for 200 steps
//                  instead of turning the knob and then knocks the pot off failed where it
//                  began to idle (docs/learned-policies.md). Shorter pauses (a grasp, a
//                  hesitation) leave the event the onset.
// Failing any event, it is where progress ended:
//   stuck          the hand idled so (idle_steps within hover_radius) after its last
//                  progress, in a stretch that ended before its final hover began: from the
//                  first such stretch's start. pi0-bc hovers beside the book for 240 steps,
//                  then wanders to hover over the caddy (docs/learned-policies.md); else
//   stuck          the hand hovered within hover_radius of where it ended for the last
//                  still_steps (40) steps or more without progress: from the later of the
//                  hover's start and the last progress
//   other          otherwise the last step of subgoal progress (0 when there was none)
// Progress is a subgoal's measure beating its best so far by `progress` (1 cm): a pick-place /
// insert / pour object nearer its target, a picked-up object higher, a taken-out one farther
// from where it started, a fixture joint farther toward its goal. A plan object jiggled at the
// end beats no best, so it does not move the onset, and a hand that hovers with a jitter is
// stuck from where the hover began (docs/learned-policies.md: older rules, a 2 cm stillness
// and the last motion of a plan object, put such onsets at step 0 or at the episode's end where
// a viewer saw the failure begin). The hand's own approach to an object is not progress: a
// hovering hand drifts toward one. Successes have no onset.
#pragma once

#include <cmath>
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
  int still_steps = 40;           // final steps of a hover that count as stuck
  int idle_steps = 100;           // steps of a hover before an event that count as stuck
  double hover_radius = 0.08;     // m around the hand's final position, or an idle stretch's start
  double progress = 0.01;         // m (or rad, m of a fixture joint) beyond a subgoal's best
};

struct FailureEvent {
  int step = 0;
  core::FailureType type = core::FailureType::kOther;
  std::string detail;  // e.g. the body involved
};

// What the tracker reads of one world state, whichever engine steps it. Bodies are numbered
// 0..NumBodies()-1, body 0 being the world (the table and everything fixed to it).
class FailureView {
 public:
  // one touch between a robot body and a body that is not the robot's
  struct Contact {
    int robot_body = 0, other_body = 0;
    double normal_force = 0;  // N
  };
  virtual ~FailureView() = default;
  virtual const Task& task() const = 0;
  virtual int NumBodies() const = 0;
  virtual int FindBody(const std::string& name) const = 0;  // -1 when there is none
  virtual std::string BodyName(int body) const = 0;
  virtual bool IsRobot(int body) const = 0;
  virtual bool IsHand(int body) const = 0;     // the gripper and its fingers
  virtual bool IsMovable(int body) const = 0;  // a free or jointed body, not a fixture
  virtual int FindSite(const std::string& name) const = 0;   // -1 when there is none
  virtual Eigen::Vector3d SitePos(int site) const = 0;
  virtual int FindJoint(const std::string& name) const = 0;  // -1 when there is none
  virtual Eigen::Vector3d BodyPos(int body) const = 0;
  virtual Eigen::Quaterniond BodyQuat(int body) const = 0;
  virtual double JointPos(int joint) const = 0;
  virtual Eigen::Vector3d HandPos() const = 0;  // the grip point between the fingers
  // whether p lies in the region of a target site: within its half sizes (plus margin)
  // sideways, from 3 cm below its bottom to 10 cm above its top
  virtual bool InSite(const Eigen::Vector3d& p, int site, double margin) const = 0;
  // every contact between a robot body and another, in the engine's order
  virtual void RobotContacts(std::vector<Contact>* out) const = 0;
};

// FailureView::InSite's region test for p in a site's frame (`local`, relative to its centre)
// with half sizes `half`: within them plus margin sideways, from 3 cm below the bottom to 10 cm
// above the top.
inline bool InSiteRegion(const Eigen::Vector3d& local, const Eigen::Vector3d& half, double margin) {
  return std::abs(local.x()) <= half.x() + margin && std::abs(local.y()) <= half.y() + margin &&
         local.z() >= -half.z() - 0.03 - margin && local.z() <= half.z() + 0.10 + margin;
}

// A MuJoCo scene's state d as a FailureView (d may be changed between calls with set_data).
class MjFailureView final : public FailureView {
 public:
  MjFailureView(const Scene& scene, const mjData* d);
  void set_data(const mjData* d) { d_ = d; }
  const Task& task() const override { return scene_.task(); }
  int NumBodies() const override { return scene_.model()->nbody; }
  int FindBody(const std::string& name) const override;
  std::string BodyName(int body) const override;
  bool IsRobot(int body) const override { return robot_[size_t(body)]; }
  bool IsHand(int body) const override { return hand_[size_t(body)]; }
  bool IsMovable(int body) const override { return scene_.model()->body_jntnum[body] > 0; }
  int FindSite(const std::string& name) const override;
  Eigen::Vector3d SitePos(int site) const override { return Eigen::Vector3d(d_->site_xpos + 3 * site); }
  int FindJoint(const std::string& name) const override;
  Eigen::Vector3d BodyPos(int body) const override;
  Eigen::Quaterniond BodyQuat(int body) const override;
  double JointPos(int joint) const override { return d_->qpos[scene_.model()->jnt_qposadr[joint]]; }
  Eigen::Vector3d HandPos() const override;
  bool InSite(const Eigen::Vector3d& p, int site, double margin) const override;
  void RobotContacts(std::vector<Contact>* out) const override;

 private:
  const Scene& scene_;
  const mjData* d_;
  std::vector<char> robot_, hand_;  // per body
};

class FailureTracker {
 public:
  // `plan` is the episode's plan (Task::Plan(variant)); `world` is read for names and indices
  // only (any state of the episode's world will do).
  FailureTracker(const FailureView& world, const std::vector<Subgoal>& plan,
                 FailureTrackerConfig config = {});
  // Records the initial state (after the env's Reset).
  void Start(const FailureView& world);
  // Watches the state after control step `step` (0-based).
  void Update(const FailureView& world, int step);
  // The same for a MuJoCo scene's state.
  FailureTracker(const Scene& scene, const std::vector<Subgoal>& plan,
                 FailureTrackerConfig config = {});
  void Start(const mjData* d);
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
  };
  struct WatchedJoint {
    int joint = -1;
    double goal = 0, sign = 1, start = 0;
    bool achieved = false;
  };
  // one subgoal's progress measures (lower is better), each against its best so far
  struct Progress {
    int object = -1;                     // index into objects_ (-1: none watched)
    int joint = -1;                      // index into joints_ (-1: none)
    Skill skill = Skill::kPickPlace;
    std::vector<int> sites;              // the object's target sites
    double best_object = 0, best_joint = 0;
  };
  double ObjectMeasure(const FailureView& world, const Progress& g) const;  // +inf: none
  double JointMeasure(const FailureView& world, const Progress& g) const;   // +inf: none
  void Record(int step, core::FailureType type, const std::string& detail);
  MjFailureView& Mj(const mjData* d);

  const Scene* scene_ = nullptr;        // built from a MuJoCo scene: for the mjData overloads
  std::optional<MjFailureView> mj_view_;
  FailureTrackerConfig config_;
  std::vector<Watched> objects_;
  std::vector<WatchedJoint> joints_;
  std::vector<int> watched_of_body_;
  std::vector<FailureView::Contact> contacts_;  // scratch
  std::vector<Progress> progress_;  // the plan's subgoals with a watched object or a joint
  std::vector<Eigen::Vector3d> ee_;  // hand position after each step
  std::vector<int> progress_steps_;  // the steps with progress, in order
  std::optional<FailureEvent> first_;
  std::vector<FailureEvent> events_;
};

}  // namespace fdb::sim
