// LIBERO's action interface on the Panda: a 7-D action [dx, dy, dz, dax, day, daz, gripper] in
// [-1, 1] sets an end-effector pose target offset from the current pose by up to max_dpos
// metres and max_drot radians, tracked by operational-space control (robosuite's OSC_POSE:
// kp 150, critical damping, a posture task in the null space, gravity and Coriolis
// compensation). The gripper maps -1 to open and +1 to closed.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

namespace fdb::sim {

using Action = std::array<double, 7>;

// Indices of the Panda inside a compiled scene (assets/robots/panda.xml).
struct PandaIndex {
  std::array<int, 7> qpos{}, dof{}, motor{};
  int finger_left_qpos = -1, finger_right_qpos = -1;
  int gripper_actuator = -1;
  int grip_site = -1;
  int hand_body = -1, link0_body = -1;
  std::array<double, 7> torque_limit{};
  static PandaIndex Find(const mjModel* m);  // throws fdb::Error when a part is missing
};

// LIBERO's initial joint configuration and an open gripper.
inline constexpr std::array<double, 7> kLiberoHome = {0.0, -0.161037, 0.0, -2.444597,
                                                      0.0, 2.226752, 0.7853982};

void SetArmJoints(const mjModel* m, mjData* d, const PandaIndex& idx,
                  const std::array<double, 7>& q, double finger_opening = 0.04);

struct OscConfig {
  double kp_pos = 150.0;
  double kp_ori = 150.0;
  double damping_ratio = 1.0;  // 1 = critical damping, kd = 2 sqrt(kp)
  double kp_null = 10.0;       // posture task toward the home configuration
  double max_dpos = 0.05;      // metres per unit action
  double max_drot = 0.5;       // radians per unit action
};

class OscController {
 public:
  OscController(const mjModel* m, const PandaIndex& idx, OscConfig config = {});

  // Sets the pose goal relative to the current end-effector pose and the gripper target.
  // Call once per control step, after mj_forward-consistent kinematics (any mj_step does).
  void SetAction(const mjData* d, const Action& action);
  // Sets an absolute pose goal (position and rotation matrix, row-major) and gripper action.
  void SetGoal(const double pos[3], const double mat[9], double gripper);
  // Writes the arm torques for the current state into d->ctrl; call before every mj_step.
  void Apply(const mjModel* m, mjData* d);
  // The posture target of the null-space task.
  void SetPosture(const std::array<double, 7>& q) { posture_ = q; }

  const double* goal_pos() const { return goal_pos_; }
  const double* goal_mat() const { return goal_mat_; }
  const OscConfig& config() const { return config_; }

 private:
  PandaIndex idx_;
  OscConfig config_;
  std::array<double, 7> posture_ = kLiberoHome;
  double goal_pos_[3] = {0, 0, 0};
  double goal_mat_[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double gripper_ctrl_ = 0.04;
  // scratch, sized once for the model: Jacobian rows (6 x nv), M^-1 J^T rows (6 x nv)
  std::vector<mjtNum> jac_, minv_jt_, vec_, mvec_;
};

// Damped least-squares inverse kinematics for the grip site: the arm configuration that puts
// it at pos / mat, starting from q_init (used to build initial states and by IK control).
// Returns the residual position error in metres.
double SolveIk(const mjModel* m, mjData* scratch, const PandaIndex& idx, const double pos[3],
               const double mat[9], std::array<double, 7>& q, int iterations = 100);

}  // namespace fdb::sim
