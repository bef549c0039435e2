// The xArm platform's tasks and episodes (issue 17): a task is the engine-independent
// sim::Task (instruction, placements, plan in the skills' vocabulary, success over SceneQuery)
// plus the bodies and sites of its Bullet scene, built in code; XArmEnv runs one episode of it
// and shows policies the same sim::Observation as the MuJoCo suites, so the scripted expert and
// every policy drive it unchanged.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/bullet/xarm.h"
#include "sim/observation.h"
#include "sim/task.h"

namespace fdb::sim::bullet {

// A box region fixed to a body of the scene (a container's inside, a cube's top face).
struct SiteSpec {
  std::string name, body;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the body's frame
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
};

class XArmTask : public Task {
 public:
  std::string SceneFile() const override { return ""; }  // the scene is Bodies() and Sites()
  virtual std::vector<BodySpec> Bodies() const = 0;       // every body Placements() names
  virtual std::vector<SiteSpec> Sites() const = 0;
  // the point Placements()' regions are relative to: in front of the arm's base
  virtual Eigen::Vector2d WorkspaceOrigin() const { return {0.40, 0.0}; }
};

// The CUBE suite of the paper's xArm setting (../shared/reference/xarm6_bullet.md): ids 0-3.
std::vector<std::unique_ptr<XArmTask>> CubeTasks();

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

class XArmEnv {
 public:
  explicit XArmEnv(const XArmTask& task, XArmEnvConfig config = {});
  // A fresh world with the episode's initial state drawn from (seed, task): the robot's start
  // and every placement uniform in its region (footprints kept apart), then settled.
  void Reset(uint64_t seed);
  void Step(const Action& action);
  Observation Observe() const;
  bool Success() const;
  int step() const { return step_; }
  bool Done() const { return step_ >= task_.MaxSteps(); }
  const XArmWorld& world() const { return *world_; }
  const std::string& instruction() const { return instruction_; }

 private:
  const XArmTask& task_;
  XArmEnvConfig config_;
  std::vector<SiteSpec> sites_;
  std::unique_ptr<XArmWorld> world_;
  std::unique_ptr<BulletSceneQuery> query_;
  std::vector<std::string> observed_targets_;
  int step_ = 0;
  EpisodeState state_;
  std::string instruction_;
};

}  // namespace fdb::sim::bullet
