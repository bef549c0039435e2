#include "sim/bullet/xarm.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/error.h"

namespace fdb::sim::bullet {

static_assert(sizeof(btScalar) == sizeof(double), "fdbench builds Bullet's double-precision libraries (bullet-float64)");

const std::array<XArmJoint, 6>& XArmJointTable() {
  constexpr double kPi = 3.14159265358979323846;
  static const std::array<XArmJoint, 6> table = {{
      {{0, 0, 0.267}, {0, 0, 0}, -2 * kPi, 2 * kPi, 50, 2.16, {-0.002, 0.02692, -0.01332}},
      {{0, 0, 0}, {-kPi / 2, 0, 0}, -2.059, 2.0944, 50, 1.71, {0.03531, -0.21398, 0.03386}},
      {{0.0535, -0.2845, 0}, {0, 0, 0}, -3.927, 0.19198, 32, 1.384, {0.06781, 0.10749, 0.01457}},
      {{0.0775, 0.3425, 0}, {-kPi / 2, 0, 0}, -2 * kPi, 2 * kPi, 32, 1.115, {-0.00021, 0.02578, -0.02538}},
      {{0, 0, 0}, {kPi / 2, 0, 0}, -1.69297, kPi, 32, 1.275, {0.05428, 0.01781, 0.00543}},
      {{0.076, 0.097, 0}, {-kPi / 2, 0, 0}, -2 * kPi, 2 * kPi, 20, 0.1096, {0, 0.00064, -0.00952}},
  }};
  return table;
}

namespace {

Eigen::Matrix3d Rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btQuaternion BtQuat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
Eigen::Matrix3d EigRot(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

// The segment a link's collision capsule spans (its frame): from its joint to the next one;
// links whose next joint sits at their own origin get a short column along z.
std::pair<Eigen::Vector3d, Eigen::Vector3d> LinkSegment(int i) {
  const auto& t = XArmJointTable();
  if (i == 5) return {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.03)};
  const Eigen::Vector3d next = t[size_t(i) + 1].xyz;
  if (next.norm() < 1e-9) return {Eigen::Vector3d(0, 0, -0.06), Eigen::Vector3d(0, 0, 0.06)};
  return {Eigen::Vector3d::Zero(), next};
}
constexpr double kLinkRadius = 0.04;

// the diagonal of a uniform solid cylinder's inertia (mass m, radius r, along a -> b) about its
// centre, in the frame a and b are given in
btVector3 CapsuleInertia(double m, double r, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double len = (b - a).norm();
  const Eigen::Vector3d d = (b - a) / len;
  const Eigen::Matrix3d inertia = m * ((3 * r * r + len * len) / 12.0 * (Eigen::Matrix3d::Identity() - d * d.transpose()) +
                                       r * r / 2.0 * d * d.transpose());
  return btVector3(inertia(0, 0), inertia(1, 1), inertia(2, 2));
}

// collision groups: the table, the arm's links, free bodies, the arm's base
constexpr int kGroupTable = 1, kGroupArm = 2, kGroupBody = 4, kGroupBase = 8;

// the gripper: a fixed body on the flange (link index 6) and two prismatic fingers (7, 8)
constexpr int kFlangeLink = 5, kGripperLink = 6, kLeftFinger = 7, kRightFinger = 8, kNumLinks = 9;
constexpr double kGripperComZ = 0.07;      // on the flange's z
constexpr double kFingerMass = 0.05;
const Eigen::Vector3d kPadHalf(0.01, 0.006, 0.03);  // a finger pad's half extents
constexpr double kPadZ = kTcpOffset - 0.01;         // the pads' centres on the flange's z

}  // namespace

DampedLeastSquares6::DampedLeastSquares6(const Eigen::Matrix<double, 6, 6>& jac, double lambda) : jac_(jac) {
  if (!(lambda > 0)) throw Error("xarm: the damped least-squares step needs lambda > 0, got " + std::to_string(lambda));
  double a[6][6];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = 0;
      for (int k = 0; k < 6; ++k) s += jac(i, k) * jac(j, k);
      a[i][j] = s + (i == j ? lambda * lambda : 0.0);
    }
  for (int j = 0; j < 6; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= l_[j][k] * l_[j][k];
    l_[j][j] = std::sqrt(d);  // positive: J J^T is semi-definite and lambda > 0
    for (int i = j + 1; i < 6; ++i) {
      double s = a[i][j];
      for (int k = 0; k < j; ++k) s -= l_[i][k] * l_[j][k];
      l_[i][j] = s / l_[j][j];
    }
  }
}

Eigen::Matrix<double, 6, 1> DampedLeastSquares6::Solve(const Eigen::Matrix<double, 6, 1>& b) const {
  double y[6], x[6];
  for (int i = 0; i < 6; ++i) {  // L y = b
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l_[i][k] * y[k];
    y[i] = s / l_[i][i];
  }
  for (int i = 5; i >= 0; --i) {  // L^T x = y
    double s = y[i];
    for (int k = i + 1; k < 6; ++k) s -= l_[k][i] * x[k];
    x[i] = s / l_[i][i];
  }
  Eigen::Matrix<double, 6, 1> out;
  for (int j = 0; j < 6; ++j) {  // J^T x
    double s = 0;
    for (int i = 0; i < 6; ++i) s += jac_(i, j) * x[i];
    out[j] = s;
  }
  return out;
}

Eigen::Vector3d RotationVector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

namespace {
// the frames of joints 1-6 (after their rotation) and the tool centre, base frame
std::array<Eigen::Isometry3d, 6> JointFrames(const ArmJoints& q) {
  std::array<Eigen::Isometry3d, 6> f;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < 6; ++i) {
    const XArmJoint& j = XArmJointTable()[i];
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translation() = j.xyz;
    step.linear() = Rpy(j.rpy) * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t = t * step;
    f[i] = t;
  }
  return f;
}
}  // namespace

Pose XArmTcp(const ArmJoints& q) {
  const Eigen::Isometry3d flange = JointFrames(q)[5];
  return {flange * Eigen::Vector3d(0, 0, kTcpOffset), flange.linear()};
}

Eigen::Matrix<double, 6, 6> XArmJacobian(const ArmJoints& q) {
  const auto f = JointFrames(q);
  const Eigen::Vector3d p = f[5] * Eigen::Vector3d(0, 0, kTcpOffset);
  Eigen::Matrix<double, 6, 6> jac;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d z = f[size_t(i)].linear().col(2), o = f[size_t(i)].translation();
    jac.block<3, 1>(0, i) = z.cross(p - o);
    jac.block<3, 1>(3, i) = z;
  }
  return jac;
}

struct XArmWorld::Impl {
  XArmConfig c;
  double dt = 0;
  int substeps = 0;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btMultiBody> arm;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::array<btMultiBodyJointMotor*, 6> joint_motors{};
  std::array<btMultiBodyJointMotor*, 2> finger_motors{};
  std::array<const btCollisionObject*, 2> finger_colliders{};
  std::unique_ptr<btRigidBody> table;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<BodySpec> specs;
  // the control step: the pose it started from, its goal, the motion between them (position;
  // rotation vector in start's frame), physics steps taken in it
  Pose start, goal;
  Eigen::Vector3d dpos = Eigen::Vector3d::Zero(), drot = Eigen::Vector3d::Zero();
  double finger_target = kFingerStroke;
  int sub = 0;
  double time = 0;
  // scratch for Bullet's kinematics and Jacobians
  mutable btAlignedObjectArray<btQuaternion> world_to_local;
  mutable btAlignedObjectArray<btVector3> local_origin;
  mutable btAlignedObjectArray<btScalar> scratch_r;
  mutable btAlignedObjectArray<btVector3> scratch_v;
  mutable btAlignedObjectArray<btMatrix3x3> scratch_m;
  mutable std::vector<btScalar> jac_row;

  ~Impl() {
    for (auto& k : constraints) world.removeMultiBodyConstraint(k.get());
    for (auto& b : bodies) world.removeRigidBody(b.get());
    if (table) world.removeRigidBody(table.get());
    for (auto& col : colliders) world.removeCollisionObject(col.get());
    if (arm) world.removeMultiBody(arm.get());
  }

  btCollisionShape* Keep(btCollisionShape* s) {
    shapes.emplace_back(s);
    return s;
  }
  btBoxShape* Box(const Eigen::Vector3d& half) {
    auto* b = new btBoxShape(Bt(half));
    b->setMargin(0.001);  // keeps the outer size; Bullet's 4 cm default is larger than a cube
    Keep(b);
    return b;
  }
  // a shape placed at `at` (position, rotation) inside a link's COM frame
  btCollisionShape* Placed(btCollisionShape* child, const Eigen::Vector3d& pos, const Eigen::Matrix3d& rot) {
    auto* compound = new btCompoundShape();
    Keep(compound);
    btTransform tr;
    tr.setOrigin(Bt(pos));
    tr.setRotation(BtQuat(rot));
    compound->addChildShape(tr, child);
    return compound;
  }
  btCollisionShape* Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double len = (b - a).norm();
    auto* cap = new btCapsuleShapeZ(kLinkRadius, len);
    Keep(cap);
    const Eigen::Matrix3d rot = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / len).toRotationMatrix();
    return Placed(cap, (a + b) / 2, rot);
  }

  void AddCollider(int link, btCollisionShape* shape, int group, int mask, double friction) {
    auto col = std::make_unique<btMultiBodyLinkCollider>(arm.get(), link);
    col->setCollisionShape(shape);
    col->setFriction(friction);
    col->setRestitution(0);
    col->setActivationState(DISABLE_DEACTIVATION);
    if (link < 0) {
      arm->setBaseCollider(col.get());
    } else {
      arm->getLink(link).m_collider = col.get();
    }
    world.addCollisionObject(col.get(), group, mask);
    colliders.push_back(std::move(col));
  }

  void Build() {
    const auto& t = XArmJointTable();
    arm = std::make_unique<btMultiBody>(kNumLinks, kBaseMass, btVector3(0.02, 0.02, 0.01), true, false);
    btTransform base;
    base.setIdentity();
    base.setOrigin(Bt(c.base_pos + Eigen::Vector3d(0, 0, kBaseComZ)));
    arm->setBaseWorldTransform(base);
    Eigen::Vector3d parent_com(0, 0, kBaseComZ);
    for (int i = 0; i < 6; ++i) {
      const XArmJoint& j = t[size_t(i)];
      const auto [a, b] = LinkSegment(i);
      arm->setupRevolute(i, j.mass, CapsuleInertia(j.mass, kLinkRadius, a, b), i - 1, BtQuat(Rpy(j.rpy)).inverse(),
                         btVector3(0, 0, 1), Bt(j.xyz - parent_com), Bt(j.com), true);
      parent_com = j.com;
    }
    // the gripper's body on the flange, then the fingers moving along its +y and -y
    const double body_mass = kGripperMass - 2 * kFingerMass;
    const Eigen::Vector3d body_half(0.03, 0.045, 0.05);
    arm->setupFixed(kGripperLink, body_mass,
                    CapsuleInertia(body_mass, 0.045, Eigen::Vector3d(0, 0, -0.05), Eigen::Vector3d(0, 0, 0.05)), kFlangeLink,
                    btQuaternion::getIdentity(), Bt(-t[5].com), btVector3(0, 0, kGripperComZ), true);
    const btVector3 finger_inertia(kFingerMass * 0.004 / 12, kFingerMass * 0.004 / 12, kFingerMass * 0.0005 / 12);
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      arm->setupPrismatic(side == 0 ? kLeftFinger : kRightFinger, kFingerMass, finger_inertia, kGripperLink,
                          btQuaternion::getIdentity(), btVector3(0, s, 0), btVector3(0, s * kPadHalf.y(), kPadZ - kGripperComZ),
                          btVector3(0, 0, 0), true);
    }
    arm->finalizeMultiDof();
    arm->setHasSelfCollision(false);
    arm->setLinearDamping(0);
    arm->setAngularDamping(0);
    arm->setCanSleep(false);
    world.addMultiBody(arm.get(), kGroupArm, kGroupTable | kGroupBody);

    // colliders (COM frames): the base's column, capsules along the links, the gripper's box and pads
    const int arm_mask = kGroupTable | kGroupBody;
    btCollisionShape* column = Keep(new btCylinderShapeZ(btVector3(0.06, 0.06, 0.13)));
    AddCollider(-1, Placed(column, Eigen::Vector3d(0, 0, 0.13 - kBaseComZ), Eigen::Matrix3d::Identity()), kGroupBase,
                kGroupBody, 0.5);
    for (int i = 0; i < 6; ++i) {
      const auto [a, b] = LinkSegment(i);
      AddCollider(i, Capsule(a - t[size_t(i)].com, b - t[size_t(i)].com), kGroupArm, arm_mask, 0.5);
    }
    AddCollider(kGripperLink, Box(body_half), kGroupArm, arm_mask, 0.5);
    AddCollider(kLeftFinger, Box(kPadHalf), kGroupArm, arm_mask, 1.0);
    AddCollider(kRightFinger, Box(kPadHalf), kGroupArm, arm_mask, 1.0);
    finger_colliders = {colliders.end()[-2].get(), colliders.end()[-1].get()};

    // motors, limits and the fingers' gear
    for (int i = 0; i < 6; ++i) {
      auto* m = new btMultiBodyJointMotor(arm.get(), i, 0, t[size_t(i)].effort * dt);
      m->setRhsClamp(kMaxJointSpeed);
      m->setPositionTarget(0, 0.0);  // velocity control: the rhs is the velocity target
      constraints.emplace_back(m);
      joint_motors[size_t(i)] = m;
      constraints.emplace_back(new btMultiBodyJointLimitConstraint(arm.get(), i, t[size_t(i)].lower, t[size_t(i)].upper));
    }
    for (int side = 0; side < 2; ++side) {
      const int link = side == 0 ? kLeftFinger : kRightFinger;
      auto* m = new btMultiBodyJointMotor(arm.get(), link, 0, kGripperForce * dt);
      m->setErp(1.0);
      m->setRhsClamp(c.finger_speed);
      constraints.emplace_back(m);
      finger_motors[size_t(side)] = m;
      constraints.emplace_back(new btMultiBodyJointLimitConstraint(arm.get(), link, 0.0, kFingerStroke));
    }
    auto* gear = new btMultiBodyGearConstraint(arm.get(), kLeftFinger, arm.get(), kRightFinger, btVector3(0, 0, 0),
                                               btVector3(0, 0, 0), btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
    gear->setGearRatio(-1);  // q_left - q_right = 0: the fingers stay mirrored
    gear->setErp(0.2);
    gear->setMaxAppliedImpulse(100.0 * dt);
    constraints.emplace_back(gear);
    for (auto& k : constraints) world.addMultiBodyConstraint(k.get());

    // the table top at z = 0
    btBoxShape* top = Box(Eigen::Vector3d(1.0, 1.0, 0.05));
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, top);
    table = std::make_unique<btRigidBody>(info);
    btTransform tt;
    tt.setIdentity();
    tt.setOrigin(btVector3(0, 0, -0.05));
    table->setWorldTransform(tt);
    table->setFriction(1.0);
    world.addRigidBody(table.get(), kGroupTable, kGroupArm | kGroupBody);
  }

  void Kinematics() {
    arm->forwardKinematics(world_to_local, local_origin);
    arm->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
  }

  Pose Tcp() const {
    const btTransform& tr = arm->getLink(kFlangeLink).m_cachedWorldTransform;
    const Eigen::Vector3d local = Eigen::Vector3d(0, 0, kTcpOffset) - XArmJointTable()[5].com;
    return {Eig(tr * Bt(local)), EigRot(tr.getBasis())};
  }

  // the Jacobian of the point p (world) fixed to the flange's link
  Eigen::Matrix<double, 6, 6> Jacobian(const Eigen::Vector3d& tcp) const {
    const btVector3 p = Bt(tcp);
    std::vector<btScalar>& row = jac_row;
    row.resize(size_t(6 + arm->getNumDofs()));
    Eigen::Matrix<double, 6, 6> jac;
    for (int r = 0; r < 6; ++r) {
      btVector3 lin(0, 0, 0), ang(0, 0, 0);
      (r < 3 ? lin : ang)[r % 3] = 1;
      arm->fillConstraintJacobianMultiDof(kFlangeLink, p, ang, lin, row.data(), scratch_r, scratch_v, scratch_m);
      for (int j = 0; j < 6; ++j) jac(r, j) = row[size_t(6 + arm->getLink(j).m_dofOffset)];
    }
    return jac;
  }

  void PhysicsStep() {
    const auto& t = XArmJointTable();
    ++sub;
    const double s = std::min(1.0, double(sub) / double(substeps));
    const Eigen::Vector3d p_ref = start.pos + s * dpos;
    const Eigen::Matrix3d r_ref = start.rot * RotationFromVector(s * drot);
    Eigen::Matrix<double, 6, 1> vel = Eigen::Matrix<double, 6, 1>::Zero();
    if (sub <= substeps) {
      const double hz = double(c.control_hz);
      vel.head<3>() = dpos * hz;
      vel.tail<3>() = start.rot * drot * hz;
    }
    const Pose x = Tcp();
    Eigen::Matrix<double, 6, 1> err;
    err.head<3>() = p_ref - x.pos;
    err.tail<3>() = RotationVector(r_ref * x.rot.transpose());
    const Eigen::Matrix<double, 6, 6> jac = Jacobian(x.pos);
    const DampedLeastSquares6 dls(jac, c.dls_lambda);
    const Eigen::Matrix<double, 6, 1> dq = dls.Solve(err);
    const Eigen::Matrix<double, 6, 1> dv = dls.Solve(vel);
    // the joint velocities that follow the reference and correct joint_erp of the error per
    // step, inside the limits; scaled as one vector where a joint would pass its top speed, so
    // the tool keeps its direction and only slows down
    Eigen::Matrix<double, 6, 1> v;
    for (int i = 0; i < 6; ++i) {
      const XArmJoint& j = t[size_t(i)];
      const double q = arm->getJointPos(i);
      v[i] = c.joint_erp * (std::clamp(q + dq[i], j.lower, j.upper) - q) / dt + dv[i];
    }
    const double top = v.cwiseAbs().maxCoeff();
    if (top > kMaxJointSpeed) v *= kMaxJointSpeed / top;
    for (int i = 0; i < 6; ++i) joint_motors[size_t(i)]->setVelocityTarget(v[i], 1.0);
    for (btMultiBodyJointMotor* m : finger_motors) {
      m->setPositionTarget(finger_target, 1.0);
      m->setVelocityTarget(0, 1.0);
    }
    world.stepSimulation(dt, 0, dt);
    time += dt;
    Kinematics();
  }
};

XArmWorld::XArmWorld(XArmConfig config) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.c = config;
  if (!(config.dls_lambda > 0)) throw Error("xarm: dls_lambda must be positive (the controller's damping)");
  if (!(config.physics_hz > 0) || config.control_hz < 1)
    throw Error("xarm: physics_hz and control_hz must be positive");
  w.dt = 1.0 / config.physics_hz;
  w.substeps = int(std::lround(config.physics_hz / config.control_hz));
  if (std::abs(w.substeps * config.control_hz - config.physics_hz) > 1e-9)
    throw Error("xarm: physics_hz must be a multiple of control_hz");
  w.world.setGravity(btVector3(0, 0, -9.81));
  w.world.getDispatchInfo().m_deterministicOverlappingPairs = true;
  btContactSolverInfo& si = w.world.getSolverInfo();
  si.m_numIterations = config.solver_iterations;
  si.m_erp2 = 0.2;
  si.m_frictionERP = 0.2;
  si.m_linearSlop = 1e-5;
  si.m_warmstartingFactor = 0.1;
  w.Build();
  SetArm(kXArmHome);
}

XArmWorld::~XArmWorld() = default;

Eigen::Vector3d BodySpec::Extent() const {
  if (parts.empty()) return half_extents;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  for (const BoxPart& p : parts) h = h.cwiseMax(p.center.cwiseAbs() + p.half_extents);
  return h;
}

int XArmWorld::AddBody(const BodySpec& spec) {
  Impl& w = *impl_;
  bool sized = spec.parts.empty() ? spec.half_extents.minCoeff() > 0 : true;
  for (const BoxPart& p : spec.parts) sized = sized && p.half_extents.minCoeff() > 0;
  if (!(spec.mass > 0) || !sized) throw Error("xarm: body '" + spec.name + "' needs a positive mass and size");
  for (const BodySpec& other : w.specs)
    if (other.name == spec.name) throw Error("xarm: two bodies named '" + spec.name + "'");
  btCollisionShape* shape = nullptr;
  if (spec.parts.empty()) {
    shape = w.Box(spec.half_extents);
  } else {
    auto* compound = new btCompoundShape();
    w.Keep(compound);
    for (const BoxPart& p : spec.parts) {
      btTransform tr;
      tr.setIdentity();
      tr.setOrigin(Bt(p.center));
      compound->addChildShape(tr, w.Box(p.half_extents));
    }
    shape = compound;
  }
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(spec.mass, inertia);  // a compound's: that of its bounding box
  btRigidBody::btRigidBodyConstructionInfo info(spec.mass, nullptr, shape, inertia);
  auto body = std::make_unique<btRigidBody>(info);
  body->setFriction(spec.friction);
  body->setRestitution(0);
  body->setActivationState(DISABLE_DEACTIVATION);
  w.world.addRigidBody(body.get(), kGroupBody, kGroupTable | kGroupArm | kGroupBody | kGroupBase);
  w.bodies.push_back(std::move(body));
  w.specs.push_back(spec);
  const int i = int(w.bodies.size()) - 1;
  SetBody(i, spec.pos, spec.yaw);
  return i;
}

int XArmWorld::NumBodies() const { return int(impl_->bodies.size()); }

int XArmWorld::FindBody(const std::string& name) const {
  for (size_t i = 0; i < impl_->specs.size(); ++i)
    if (impl_->specs[i].name == name) return int(i);
  throw Error("xarm: no body named '" + name + "'");
}

bool XArmWorld::InContact(int a, int b) const {
  const Impl& w = *impl_;
  auto is = [&](const btCollisionObject* o, int which) {
    if (which == kGripper) return o == w.finger_colliders[0] || o == w.finger_colliders[1];
    return o == w.bodies.at(size_t(which)).get();
  };
  const btCollisionDispatcher& d = w.dispatcher;
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(m);
    const bool match = (is(pm->getBody0(), a) && is(pm->getBody1(), b)) || (is(pm->getBody0(), b) && is(pm->getBody1(), a));
    if (!match) continue;
    for (int c = 0; c < pm->getNumContacts(); ++c)
      if (pm->getContactPoint(c).getDistance() < 1e-3) return true;
  }
  return false;
}
std::vector<XArmWorld::RobotContact> XArmWorld::RobotContacts() const {
  const Impl& w = *impl_;
  // which of ours an object is: a free body's index, kTable, or -1 for the arm
  auto which = [&](const btCollisionObject* o) {
    if (o == w.table.get()) return kTable;
    for (size_t i = 0; i < w.bodies.size(); ++i)
      if (o == w.bodies[i].get()) return int(i);
    return -1;
  };
  std::vector<RobotContact> out;
  const btCollisionDispatcher& d = w.dispatcher;
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(m);
    const auto* l0 = btMultiBodyLinkCollider::upcast(pm->getBody0());
    const auto* l1 = btMultiBodyLinkCollider::upcast(pm->getBody1());
    if ((l0 != nullptr) == (l1 != nullptr)) continue;  // arm with arm, or neither
    const btMultiBodyLinkCollider* link = l0 ? l0 : l1;
    const int body = which(l0 ? pm->getBody1() : pm->getBody0());
    if (body == -1) continue;
    double impulse = 0;
    bool touching = false;
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      const btManifoldPoint& p = pm->getContactPoint(c);
      if (p.getDistance() >= 1e-3) continue;
      touching = true;
      impulse += p.getAppliedImpulse();
    }
    if (touching) out.push_back({body, link->m_link >= kGripperLink, std::abs(impulse) / w.dt});
  }
  return out;
}

std::vector<XArmWorld::Shape> XArmWorld::Shapes() const {
  const Impl& w = *impl_;
  std::vector<Shape> out;
  // a shape and the compounds' children under it, at tr (the shape's frame in the world)
  std::function<void(const btCollisionShape*, const btTransform&, const std::array<float, 4>&)> add =
      [&](const btCollisionShape* shape, const btTransform& tr, const std::array<float, 4>& rgba) {
        Shape s;
        s.pose = {Eig(tr.getOrigin()), EigRot(tr.getBasis())};
        s.rgba = rgba;
        switch (shape->getShapeType()) {
          case COMPOUND_SHAPE_PROXYTYPE: {
            const auto* c = static_cast<const btCompoundShape*>(shape);
            for (int i = 0; i < c->getNumChildShapes(); ++i)
              add(c->getChildShape(i), tr * c->getChildTransform(i), rgba);
            return;
          }
          case BOX_SHAPE_PROXYTYPE:
            s.kind = Shape::kBox;
            s.size = Eig(static_cast<const btBoxShape*>(shape)->getHalfExtentsWithMargin());
            break;
          case CAPSULE_SHAPE_PROXYTYPE: {
            const auto* c = static_cast<const btCapsuleShape*>(shape);
            s.kind = Shape::kCapsule;
            s.size = Eigen::Vector3d(c->getRadius(), c->getHalfHeight(), 0);
            break;
          }
          case CYLINDER_SHAPE_PROXYTYPE: {
            const btVector3 h = static_cast<const btCylinderShape*>(shape)->getHalfExtentsWithMargin();
            s.kind = Shape::kCylinder;
            s.size = Eigen::Vector3d(h.x(), h.z(), 0);
            break;
          }
          default:
            throw Error("xarm: cannot draw a Bullet shape of type " + std::to_string(shape->getShapeType()));
        }
        out.push_back(s);
      };
  add(w.table->getCollisionShape(), w.table->getWorldTransform(), {0.55f, 0.42f, 0.30f, 1.f});
  for (const auto& col : w.colliders) {
    const bool pad = col->m_link >= kLeftFinger;
    add(col->getCollisionShape(), col->getWorldTransform(),
        pad ? std::array<float, 4>{0.15f, 0.15f, 0.15f, 1.f} : std::array<float, 4>{0.92f, 0.92f, 0.92f, 1.f});
  }
  for (size_t i = 0; i < w.bodies.size(); ++i) {
    const BodySpec& spec = w.specs[i];
    const btCollisionShape* shape = w.bodies[i]->getCollisionShape();
    const btTransform& tr = w.bodies[i]->getWorldTransform();
    if (spec.parts.empty()) {
      add(shape, tr, spec.rgba);
      continue;
    }
    const auto* c = static_cast<const btCompoundShape*>(shape);  // one child per part (AddBody)
    for (int k = 0; k < c->getNumChildShapes(); ++k) {
      const std::array<float, 4>& part = spec.parts[size_t(k)].rgba;
      add(c->getChildShape(k), tr * c->getChildTransform(k), part[3] > 0 ? part : spec.rgba);
    }
  }
  return out;
}

const BodySpec& XArmWorld::body_spec(int i) const { return impl_->specs.at(size_t(i)); }

void XArmWorld::SetArm(const ArmJoints& q, double finger) {
  Impl& w = *impl_;
  for (int i = 0; i < 6; ++i) {
    w.arm->setJointPos(i, q[size_t(i)]);
    w.arm->setJointVel(i, 0);
  }
  for (int link : {kLeftFinger, kRightFinger}) {
    w.arm->setJointPos(link, std::clamp(finger, 0.0, kFingerStroke));
    w.arm->setJointVel(link, 0);
  }
  w.Kinematics();
  w.start = w.goal = w.Tcp();
  w.dpos.setZero();
  w.drot.setZero();
  w.finger_target = std::clamp(finger, 0.0, kFingerStroke);
  w.sub = w.substeps;
}

void XArmWorld::SetBody(int i, const Eigen::Vector3d& pos, double yaw) {
  btRigidBody& b = *impl_->bodies.at(size_t(i));
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(Bt(pos));
  tr.setRotation(btQuaternion(btVector3(0, 0, 1), yaw));
  b.setWorldTransform(tr);
  b.setLinearVelocity(btVector3(0, 0, 0));
  b.setAngularVelocity(btVector3(0, 0, 0));
  b.clearForces();
}

void XArmWorld::SetAction(const Action& action) {
  Impl& w = *impl_;
  for (double a : action)
    if (!std::isfinite(a)) throw Error("xarm: the action has a non-finite component");
  auto clip = [](double v) { return std::clamp(v, -1.0, 1.0); };
  w.start = w.Tcp();
  w.goal.pos = w.start.pos + w.c.max_dpos * Eigen::Vector3d(clip(action[0]), clip(action[1]), clip(action[2]));
  w.goal.rot =
      RotationFromVector(w.c.max_drot * Eigen::Vector3d(clip(action[3]), clip(action[4]), clip(action[5]))) * w.start.rot;
  w.finger_target = kFingerStroke * (1.0 - clip(action[6])) / 2.0;  // -1 open, +1 closed
  w.dpos = w.goal.pos - w.start.pos;
  w.drot = RotationVector(w.start.rot.transpose() * w.goal.rot);
  w.sub = 0;
}

void XArmWorld::Step(const Action& action) {
  SetAction(action);
  for (int k = 0; k < impl_->substeps; ++k) impl_->PhysicsStep();
}

void XArmWorld::PhysicsStep() { impl_->PhysicsStep(); }
int XArmWorld::substeps() const { return impl_->substeps; }
double XArmWorld::time() const { return impl_->time; }
Pose XArmWorld::Tcp() const { return impl_->Tcp(); }
const Pose& XArmWorld::goal() const { return impl_->goal; }
Eigen::Matrix<double, 6, 6> XArmWorld::Jacobian() const { return impl_->Jacobian(impl_->Tcp().pos); }
const XArmConfig& XArmWorld::config() const { return impl_->c; }

ArmJoints XArmWorld::Joints() const {
  ArmJoints q;
  for (int i = 0; i < 6; ++i) q[size_t(i)] = impl_->arm->getJointPos(i);
  return q;
}

ArmJoints XArmWorld::JointVelocities() const {
  ArmJoints v;
  for (int i = 0; i < 6; ++i) v[size_t(i)] = impl_->arm->getJointVel(i);
  return v;
}

std::array<double, 2> XArmWorld::Fingers() const {
  return {impl_->arm->getJointPos(kLeftFinger), impl_->arm->getJointPos(kRightFinger)};
}

double XArmWorld::GripperOpening() const {
  const auto f = Fingers();
  return f[0] + f[1];
}

Pose XArmWorld::BodyPose(int i) const {
  const btTransform& tr = impl_->bodies.at(size_t(i))->getWorldTransform();
  return {Eig(tr.getOrigin()), EigRot(tr.getBasis())};
}

Eigen::Vector3d XArmWorld::BodyVelocity(int i) const { return Eig(impl_->bodies.at(size_t(i))->getLinearVelocity()); }

std::vector<double> XArmWorld::StateVector() const {
  const Impl& w = *impl_;
  std::vector<double> s;
  for (int i = 0; i < kNumLinks; ++i) {
    if (w.arm->getLink(i).m_dofCount == 0) continue;
    s.push_back(w.arm->getJointPos(i));
    s.push_back(w.arm->getJointVel(i));
  }
  for (const auto& b : w.bodies) {
    const btTransform& tr = b->getWorldTransform();
    const btQuaternion q = tr.getRotation();
    for (double v : {tr.getOrigin().x(), tr.getOrigin().y(), tr.getOrigin().z(), q.x(), q.y(), q.z(), q.w()}) s.push_back(v);
    for (const btVector3& v : {b->getLinearVelocity(), b->getAngularVelocity()})
      for (int k = 0; k < 3; ++k) s.push_back(v[k]);
  }
  return s;
}

std::string XArmWorld::Problem() const {
  const std::vector<double> s = StateVector();
  for (size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s[i])) return "state entry " + std::to_string(i) + " is not finite";
  return "";
}

}  // namespace fdb::sim::bullet
