// What a policy perceives at one control step; free of MuJoCo types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "sim/image.h"

namespace fdb::sim {

// the 7-D delta end-effector action [dx, dy, dz, dax, day, daz, gripper], each in [-1, 1]
using Action = std::array<double, 7>;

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
  // rendered camera images, ObservationCameras() order, all of Policy::ImageSize() square;
  // empty for policies that ask for none (bench::RunEpisode fills them)
  std::vector<Image> images;

  const ObjectState& object(const std::string& name) const;  // FDB_CHECKs that it exists
  const ObjectState& site(const std::string& name) const;    // sites, then targets
  double joint(const std::string& name) const;
};

// The cameras of Observation::images, in order; both exist in every scene (the room's or the
// suite's agentview, the Panda's wrist camera).
inline const std::vector<std::string>& ObservationCameras() {
  static const std::vector<std::string> cameras = {"agentview", "eye_in_hand"};
  return cameras;
}

// What a learned policy sees of its own body (no object poses): ee_pos (3), the first two
// columns of ee_rot (6, column-major: r00 r10 r20 r01 r11 r21) and gripper_opening (1).
constexpr int kProprioDim = 10;
inline std::array<float, kProprioDim> Proprio(const Observation& obs) {
  std::array<float, kProprioDim> p{};
  for (int i = 0; i < 3; ++i) p[i] = static_cast<float>(obs.ee_pos[i]);
  for (int c = 0; c < 2; ++c) {
    for (int r = 0; r < 3; ++r) p[3 + 3 * c + r] = static_cast<float>(obs.ee_rot(r, c));
  }
  p[9] = static_cast<float>(obs.gripper_opening);
  return p;
}

}  // namespace fdb::sim
