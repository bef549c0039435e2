// What a policy perceives at one control step; free of MuJoCo types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace fdb::sim {

struct ObjectState {
  std::string name;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();
  Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();  // collision box, object frame
};

struct Observation {
  int step = 0;                    // control steps since the episode started
  Eigen::Vector3d ee_pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ee_rot = Eigen::Matrix3d::Identity();
  double gripper_opening = 0.0;    // distance between the finger pads, metres
  std::array<double, 7> joint_pos{}, joint_vel{};
  std::vector<ObjectState> objects;  // Task::Objects() order, as the simulator has them
  // targets named by the task's plan (region sites), same order as Task::Plan(variant)
  std::vector<ObjectState> targets;
  // Task::ObservedSites() (half_extent = site size) and Task::ObservedJoints()
  std::vector<ObjectState> sites;
  std::vector<std::pair<std::string, double>> joints;
  double table_top = 0.0;
  int variant = 0;                 // the episode's task variant (sim::Task::NumVariants)
  const std::string* instruction = nullptr;  // the episode's, owned by the Env

  const ObjectState& object(const std::string& name) const;  // FDB_CHECKs that it exists
  const ObjectState& site(const std::string& name) const;    // sites, then targets
  double joint(const std::string& name) const;
};

}  // namespace fdb::sim
