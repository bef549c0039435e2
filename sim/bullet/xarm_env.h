// The xArm platform's tasks and episodes (issue 17): a task is the engine-independent
// sim::Task (instruction, placements, plan in the skills' vocabulary, success over SceneQuery)
// plus the bodies and sites of its Bullet scene, built in code; XArmEnv runs one episode of it
// and shows policies the same sim::Observation as the MuJoCo suites, so the scripted expert and
// every policy drive it unchanged.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/bullet/xarm.h"
#include "sim/environment.h"
#include "sim/failure.h"
#include "sim/init_states.h"
#include "sim/observation.h"
#include "sim/task.h"
#include "sim/world.h"

namespace fdb::sim::bullet {

// A box region fixed to a body of the scene (a container's inside, a cube's top face).
struct SiteSpec {
  std::string name, body;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the body's frame
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
};

class XArmTask : public Task {
 public:
  std::string Engine() const override { return "bullet"; }
  std::string SceneFile() const override { return ""; }  // the scene is Bodies() and Sites()
  virtual std::vector<BodySpec> Bodies() const = 0;       // every body Placements() names
  virtual std::vector<SiteSpec> Sites() const = 0;
  // the point Placements()' regions are relative to: in front of the arm's base
  virtual Eigen::Vector2d WorkspaceOrigin() const { return {0.40, 0.0}; }
};

// The CUBE suite of the paper's xArm setting (../shared/reference/xarm6_bullet.md): ids 0-3.
std::vector<std::unique_ptr<XArmTask>> CubeTasks();
// The KITCHEN suite (duck, carrot, bowl, plate): ids 0-3.
std::vector<std::unique_ptr<XArmTask>> KitchenTasks();

// SceneQuery over an XArmWorld and its task's sites; "gripper" names the fingers in InContact.
class BulletSceneQuery final : public SceneQuery {
 public:
  BulletSceneQuery(const XArmWorld& world, const std::vector<SiteSpec>& sites) : w_(world), sites_(sites) {}
  Eigen::Vector3d BodyPos(const std::string& body) const override;
  Eigen::Quaterniond BodyQuat(const std::string& body) const override;
  Eigen::Vector3d SitePos(const std::string& site) const override;
  Eigen::Matrix3d SiteRot(const std::string& site) const override;
  Eigen::Vector3d SiteSize(const std::string& site) const override;
  bool InContact(const std::string& body_a, const std::string& body_b) const override;
  double JointPos(const std::string& joint) const override;  // none here: fdb::Error
  double TableTop() const override { return 0.0; }

 private:
  const SiteSpec& Site(const std::string& name) const;
  int Body(const std::string& name) const;
  const XArmWorld& w_;
  const std::vector<SiteSpec>& sites_;
};

struct XArmEnvConfig {
  XArmConfig arm;
  int settle_steps = 10;          // no-op control steps after reset, not counted
  double start_joint_noise = 0.05;  // the robot's start: home plus U(-noise, noise) per joint (rad)
  double yaw_noise = 0.25;          // objects: their class yaw plus U(-noise, noise) (rad)
};

// An XArmWorld as the failure tracker sees it. Bodies: 0 the table, 1..N the world's free
// bodies (index + 1), N + 1 the arm's links, N + 2 the gripper with its fingers (the hand).
class BulletFailureView final : public FailureView {
 public:
  BulletFailureView(const XArmTask& task, const std::vector<SiteSpec>& sites) : task_(task), sites_(sites) {}
  void set_world(const XArmWorld* world, const BulletSceneQuery* query) { w_ = world, q_ = query; }
  const Task& task() const override { return task_; }
  int NumBodies() const override { return w_->NumBodies() + 3; }
  int FindBody(const std::string& name) const override;
  std::string BodyName(int body) const override;
  bool IsRobot(int body) const override { return body > w_->NumBodies(); }
  bool IsHand(int body) const override { return body == w_->NumBodies() + 2; }
  bool IsMovable(int body) const override { return body > 0 && body <= w_->NumBodies(); }
  int FindSite(const std::string& name) const override;
  Eigen::Vector3d SitePos(int site) const override;
  int FindJoint(const std::string&) const override { return -1; }  // the scenes have none
  Eigen::Vector3d BodyPos(int body) const override;
  Eigen::Quaterniond BodyQuat(int body) const override;
  double JointPos(int joint) const override;
  Eigen::Vector3d HandPos() const override { return w_->Tcp().pos; }
  bool InSite(const Eigen::Vector3d& p, int site, double margin) const override;
  void RobotContacts(std::vector<Contact>* out) const override;

 private:
  const XArmTask& task_;
  const std::vector<SiteSpec>& sites_;
  const XArmWorld* w_ = nullptr;
  const BulletSceneQuery* q_ = nullptr;
};

// The Bullet engine behind the seam (sim/environment.h). Every Reset builds a fresh world
// (Bullet's determinism: the same insertion order, no state carried over). Drawing goes through
// a MuJoCo twin built once from the world's shapes: one mocap body per shape, moved to the
// shape's pose before each frame, with the agentview camera in front of the table and the
// eye-in-hand camera on the gripper.
class XArmEnv final : public Environment {
 public:
  explicit XArmEnv(const XArmTask& task, XArmEnvConfig config = {});
  ~XArmEnv() override;
  std::string Engine() const override { return "bullet"; }
  const Task& task() const override { return task_; }
  // A fresh world from stored initial state `init_index` of the task
  // (assets/init_states/<suite>/<task>.json) or, for init_index < 0, past the stored count or
  // without a file, from the state SampleXArmStart draws from (seed, task); then settled.
  void Reset(uint64_t seed, int init_index = -1) override;
  const InitStates* init_states() const { return init_states_ ? &*init_states_ : nullptr; }
  void Step(const Action& action) override;
  Observation Observe() const override;
  bool Success() const override;
  int variant() const override { return state_.variant; }
  const std::string& instruction() const override { return instruction_; }
  int step() const override { return step_; }
  const FailureView& failure_view() const override { return view_; }
  const mjModel* RenderModel() const override { return twin_.get(); }
  const mjData* RenderData() const override;
  std::unique_ptr<EnvState> Save() const override;
  void Load(const EnvState& state) override;  // a fresh world, the saved actions stepped again
  std::string Difference(const EnvState& state) const override;  // over XArmWorld::StateVector()
  const XArmWorld& world() const { return *world_; }

 private:
  const XArmTask& task_;
  XArmEnvConfig config_;
  std::vector<SiteSpec> sites_;
  std::unique_ptr<XArmWorld> world_;
  std::unique_ptr<BulletSceneQuery> query_;
  BulletFailureView view_;
  int step_ = 0;
  EpisodeState state_;
  std::string instruction_;
  uint64_t seed_ = 0;
  int init_index_ = -1;
  std::vector<Action> executed_;  // since Reset (what Load replays)
  std::optional<InitStates> init_states_;
  ModelPtr twin_;
  DataPtr twin_data_;
  mutable int twin_synced_ = -1;  // the step the twin's poses were copied at
  mutable uint64_t twin_episode_ = 0;  // the episode (counted by Reset) they were copied in
  uint64_t episode_ = 0;
};

// An xArm episode's start: the six arm joints, then (x, y, z, yaw) of every body of
// task.Bodies() in order (the placed ones uniform in their regions with their footprints apart,
// the others where their spec puts them), drawn from InitStateRng(task, seed).
int XArmStartSize(const XArmTask& task);
std::vector<double> SampleXArmStart(const XArmTask& task, uint64_t seed, const XArmEnvConfig& config);
// One start per seed as stored initial states (nq = XArmStartSize, nu = 0; the default config).
InitStates SampleXArmInitStates(const XArmTask& task, const std::vector<uint64_t>& seeds);

// The MJCF of the drawing twin of these shapes (exposed for tests).
std::string TwinMjcf(const std::vector<XArmWorld::Shape>& shapes);

}  // namespace fdb::sim::bullet
