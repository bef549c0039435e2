// A compiled scene for one task (shared, read-only, by every worker) and the queries that
// task predicates are written against, so that task code does not touch MuJoCo arrays.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <unordered_map>

#include "sim/controller.h"
#include "sim/world.h"

namespace fdb::sim {

class Task;

// Pose queries on one mjData, by name (ids resolved through the scene's cache).
class SceneQuery {
 public:
  virtual ~SceneQuery() = default;
  virtual Eigen::Vector3d BodyPos(const std::string& body) const = 0;
  virtual Eigen::Quaterniond BodyQuat(const std::string& body) const = 0;
  virtual Eigen::Vector3d SitePos(const std::string& site) const = 0;
  virtual Eigen::Matrix3d SiteRot(const std::string& site) const = 0;
  virtual Eigen::Vector3d SiteSize(const std::string& site) const = 0;
  virtual bool InContact(const std::string& body_a, const std::string& body_b) const = 0;
  virtual double JointPos(const std::string& joint) const = 0;
  virtual double TableTop() const = 0;
};

// The model of one task's scene: loaded once, the robot placed on its mount, names cached.
class Scene {
 public:
  explicit Scene(const Task& task);  // throws fdb::Error when the MJCF fails or warns
  const mjModel* model() const { return model_.get(); }
  const Task& task() const { return task_; }
  const PandaIndex& panda() const { return panda_; }
  double table_top() const { return table_top_; }
  // the point the task's regions are relative to (x, y); the table centre unless the room
  // says otherwise (<numeric name="workspace_origin">)
  const Eigen::Vector2d& workspace_origin() const { return origin_; }
  int body(const std::string& name) const;  // throws fdb::Error for unknown names
  int site(const std::string& name) const;
  int joint(const std::string& name) const;

 private:
  const Task& task_;
  ModelPtr model_;
  PandaIndex panda_;
  double table_top_ = 0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  std::unordered_map<std::string, int> bodies_, sites_, joints_;
};

// SceneQuery over a scene and one of its mjData.
class MjSceneQuery final : public SceneQuery {
 public:
  MjSceneQuery(const Scene& scene, const mjData* d) : scene_(scene), d_(d) {}
  Eigen::Vector3d BodyPos(const std::string& body) const override;
  Eigen::Quaterniond BodyQuat(const std::string& body) const override;
  Eigen::Vector3d SitePos(const std::string& site) const override;
  Eigen::Matrix3d SiteRot(const std::string& site) const override;
  Eigen::Vector3d SiteSize(const std::string& site) const override;
  bool InContact(const std::string& body_a, const std::string& body_b) const override;
  double JointPos(const std::string& joint) const override;
  double TableTop() const override { return scene_.table_top(); }

 private:
  const Scene& scene_;
  const mjData* d_;
};

// Places a free body (by its root body name) at pos with a yaw, at rest.
void SetFreeBodyPose(const Scene& scene, mjData* d, const std::string& body,
                     const Eigen::Vector3d& pos, double yaw);

}  // namespace fdb::sim
