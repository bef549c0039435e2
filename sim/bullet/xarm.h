// The second platform's robot (issue 17): a UFactory xArm 6 with its gripper, built in code as
// a Bullet Featherstone multibody (Debian's Bullet 3.24 has no URDF importer), in a world of its
// own with a table top and free rigid bodies, driven by the same 7-D delta end-effector action
// as the Panda: [dx, dy, dz, dax, day, daz, gripper] in [-1, 1] at 20 Hz on 500 Hz physics.
//
// Facts (../shared/reference/xarm6_bullet.md, from xarm6.urdf.xacro): six revolute joints about
// their local z axes with the URDF's origins, limits, efforts, link masses and COMs; the inertias
// are not in the reference and are those of a uniform capsule of each link's mass along its
// segment, diagonalised in the link frame. The gripper's four-bar linkages are two symmetric
// prismatic fingers of 0-42 mm each (a gear constraint keeps them mirrored), closing with 30 N;
// grasps hold by friction only.
//
// Control: each action sets a pose goal offset from the current tool-centre pose by up to
// max_dpos metres and max_drot radians (world axes), reached by a straight line in position and
// a geodesic in rotation over the control period. Every physics step a damped-least-squares
// step through Bullet's Jacobian (btMultiBody::fillConstraintJacobianMultiDof) turns the
// reference's velocity and a share of its error into joint velocities, scaled down together
// where one would pass 3.14 rad/s, which velocity motors (btMultiBodyJointMotor, impulse-limited
// by the joints' efforts) hold.
//
// Determinism: one world per XArmWorld (no shared state, no deactivation, deterministic
// overlapping pairs, built in a fixed insertion order), so the same calls give the same bits on
// any thread.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace fdb::sim::bullet {

using Action = std::array<double, 7>;  // the same as sim::Action
using ArmJoints = std::array<double, 6>;

struct XArmJoint {
  Eigen::Vector3d xyz;  // origin in the parent link's frame (m)
  Eigen::Vector3d rpy;  // origin rotation, URDF roll-pitch-yaw
  double lower, upper;  // limits (rad)
  double effort;        // N m
  double mass;          // the child link's (kg)
  Eigen::Vector3d com;  // the child link's centre of mass in its frame (m)
};
// joints 1-6, the reference's table
const std::array<XArmJoint, 6>& XArmJointTable();

inline constexpr double kBaseMass = 2.7;
inline constexpr double kBaseComZ = 0.091;
inline constexpr double kTcpOffset = 0.172;     // tool centre from the flange, along its z
inline constexpr double kFingerStroke = 0.042;  // per finger (0-84 mm between the pads)
inline constexpr double kGripperForce = 30.0;   // N, per finger
inline constexpr double kGripperMass = 0.8;     // kg, fingers included
inline constexpr double kMaxJointSpeed = 3.14;  // rad/s (the URDF's)
// the arm's start: the tool pointing down 0.41 m in front of the base, 0.20 m above it
inline constexpr ArmJoints kXArmHome = {0.0, -0.2, -0.9, 0.0, 1.1, 0.0};

struct Pose {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
};

// Forward kinematics from the joint table (independent of Bullet, for checking it): the
// tool-centre pose in the base frame, and its geometric Jacobian (rows: linear velocity, then
// angular velocity, world axes of the base frame; columns: joints 1-6).
Pose XArmTcp(const ArmJoints& q);
Eigen::Matrix<double, 6, 6> XArmJacobian(const ArmJoints& q);

// The rotation vector of R (axis times angle, in [0, pi]) and back.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& r);
Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& v);

// The Cartesian controller's damped least-squares step, J^T (J J^T + lambda^2 I)^-1 b, in plain
// loops of one fixed order: a Cholesky factor of the 6 x 6 matrix, then two triangular solves.
// Eigen's LDLT rounds otherwise with the vector width, so an AVX2 build and an AVX-512 one gave
// different joint velocities and, over a rollout, different xArm episodes (issue 21); xarm.cc
// is compiled without auto-vectorization (sim/CMakeLists.txt), so these loops round the same
// in AVX2 and AVX-512 Release builds (not without FMA, nor at the sanitizers' -Og: GCC contracts
// the products otherwise there). One factorization serves several right-hand sides.
class DampedLeastSquares6 {
 public:
  DampedLeastSquares6(const Eigen::Matrix<double, 6, 6>& jac, double lambda);  // lambda > 0
  Eigen::Matrix<double, 6, 1> Solve(const Eigen::Matrix<double, 6, 1>& b) const;

 private:
  Eigen::Matrix<double, 6, 6> jac_;
  double l_[6][6] = {};
};

struct XArmConfig {
  double physics_hz = 500.0;
  int control_hz = 20;
  double max_dpos = 0.05;    // metres per unit action
  double max_drot = 0.5;     // radians per unit action
  double dls_lambda = 0.01;  // damped least squares
  double joint_erp = 0.2;    // share of the joint error corrected per physics step
  double finger_speed = 0.2; // m/s
  int solver_iterations = 50;
  Eigen::Vector3d base_pos = Eigen::Vector3d::Zero();  // the arm's base on the table top (z = 0)
};

// A box of a compound body, in the body's frame.
struct BoxPart {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.025);
  std::array<float, 4> rgba = {0, 0, 0, 0};  // drawn in the body's colour while alpha is 0
};

// One rigid body of the world: a box, or a compound of boxes (a container's floor and walls).
struct BodySpec {
  std::string name;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.025);  // a box, when parts is empty
  std::vector<BoxPart> parts;
  double mass = 0.05;
  double friction = 1.0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::array<float, 4> rgba = {0.8f, 0.8f, 0.8f, 1.f};
  // the box around the body's origin that holds every part (its observed extent)
  Eigen::Vector3d Extent() const;
};

class XArmWorld {
 public:
  explicit XArmWorld(XArmConfig config = {});
  ~XArmWorld();
  XArmWorld(const XArmWorld&) = delete;
  XArmWorld& operator=(const XArmWorld&) = delete;

  // Adds a free body resting at spec.pos; returns its index. Bodies are added before the
  // first step, always in the same order (determinism).
  int AddBody(const BodySpec& spec);
  int NumBodies() const;
  const BodySpec& body_spec(int i) const;
  int FindBody(const std::string& name) const;  // fdb::Error naming unknown bodies
  // whether two bodies touch now (a contact point within 1 mm); kGripper for the fingers
  static constexpr int kGripper = -1;
  bool InContact(int a, int b) const;
  // Every touch of the arm with a free body or the table (body index, or kTable): whether the
  // gripper or a finger touches it, and the normal force the solver applied (N), over the
  // pair's contact points within 1 mm; one entry per touching pair, in Bullet's order.
  static constexpr int kTable = -2;
  struct RobotContact {
    int body = 0;
    bool hand = false;
    double force = 0;
  };
  std::vector<RobotContact> RobotContacts() const;
  // Every collision shape of the table, the arm and the bodies with its world pose, for
  // drawing: the same shapes in the same order for the same bodies. `size` is MuJoCo's geom
  // size: a box's half extents; a capsule's or cylinder's radius and half length (along z).
  struct Shape {
    enum Kind { kBox, kCapsule, kCylinder } kind = kBox;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    Pose pose;
    std::array<float, 4> rgba = {0.8f, 0.8f, 0.8f, 1.f};
  };
  std::vector<Shape> Shapes() const;

  // Puts the arm at q, both fingers at `finger` metres open, at rest, the goal at its pose.
  void SetArm(const ArmJoints& q, double finger = kFingerStroke);
  // Puts body i at pos / yaw, at rest.
  void SetBody(int i, const Eigen::Vector3d& pos, double yaw);

  // One control step: the action sets the goal, then substeps() physics steps.
  void Step(const Action& action);
  void SetAction(const Action& action);
  void PhysicsStep();
  int substeps() const;
  double time() const;  // seconds simulated

  Pose Tcp() const;  // from Bullet's link transforms
  const Pose& goal() const;
  ArmJoints Joints() const;
  ArmJoints JointVelocities() const;
  std::array<double, 2> Fingers() const;  // each finger's opening (m)
  double GripperOpening() const;          // between the pads (m)
  Pose BodyPose(int i) const;
  Eigen::Vector3d BodyVelocity(int i) const;
  // The 6 x 6 Jacobian of the tool centre at the current state, from Bullet (rows as XArmJacobian)
  Eigen::Matrix<double, 6, 6> Jacobian() const;

  // Every coordinate, velocity and body pose, for determinism checks; "" or the first
  // non-finite quantity's name from Problem()
  std::vector<double> StateVector() const;
  std::string Problem() const;
  const XArmConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdb::sim::bullet
