// The xArm 6 on Bullet (issue 17): its kinematics against Bullet's and against finite
// differences, the Cartesian controller's tests as for the Panda, the gripper, a friction grasp
// at full speed, and bit-identical reruns on one and two threads.
#include "sim/bullet/xarm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/error.h"

namespace fdb::sim::bullet {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

ArmJoints SomeJoints(int k) {
  // spread over the workspace, inside every joint's limits
  const double s = 0.37 * k;
  return {0.8 * std::sin(s), -0.5 + 0.4 * std::cos(1.3 * s), -1.2 + 0.5 * std::sin(0.7 * s), 0.9 * std::cos(s),
          1.0 + 0.4 * std::sin(1.7 * s), 1.1 * std::sin(0.5 * s)};
}

TEST(XArmKinematics, BulletsLinksAndJacobianMatchTheJointTable) {
  XArmWorld w;
  for (int k = 0; k < 8; ++k) {
    const ArmJoints q = SomeJoints(k);
    w.SetArm(q);
    const Pose ours = XArmTcp(q), bullets = w.Tcp();
    EXPECT_LT((ours.pos - bullets.pos).norm(), 1e-9) << "pose " << k;
    EXPECT_LT((ours.rot - bullets.rot).norm(), 1e-9) << "pose " << k;
    EXPECT_LT((XArmJacobian(q) - w.Jacobian()).norm(), 1e-9) << "pose " << k;
  }
}

TEST(XArmKinematics, JacobianMatchesFiniteDifferences) {
  // the largest difference between a Jacobian and central differences of XArmTcp at q
  auto fd_error = [](const ArmJoints& q, const Eigen::Matrix<double, 6, 6>& jac) {
    const double h = 1e-6;
    double worst = 0;
    for (int j = 0; j < 6; ++j) {
      ArmJoints qp = q, qm = q;
      qp[size_t(j)] += h;
      qm[size_t(j)] -= h;
      const Pose a = XArmTcp(qp), b = XArmTcp(qm);
      const Eigen::Vector3d lin = (a.pos - b.pos) / (2 * h);
      const Eigen::Vector3d ang = RotationVector(a.rot * b.rot.transpose()) / (2 * h);
      worst = std::max({worst, (lin - jac.block<3, 1>(0, j)).norm(), (ang - jac.block<3, 1>(3, j)).norm()});
    }
    return worst;
  };
  for (int k = 0; k < 5; ++k) EXPECT_LT(fd_error(SomeJoints(k), XArmJacobian(SomeJoints(k))), 1e-6) << "pose " << k;
  // and the comparison catches a column 1 % off
  Eigen::Matrix<double, 6, 6> wrong = XArmJacobian(SomeJoints(1));
  wrong.col(2) *= 1.01;
  EXPECT_GT(fd_error(SomeJoints(1), wrong), 1e-4);
}

TEST(XArmKinematics, HomePointsTheToolDownInFrontOfTheBase) {
  const Pose home = XArmTcp(kXArmHome);
  EXPECT_NEAR(home.pos.x(), 0.41, 0.01);
  EXPECT_NEAR(home.pos.y(), 0.0, 1e-9);
  EXPECT_NEAR(home.pos.z(), 0.20, 0.01);
  EXPECT_GT(-home.rot.col(2).z(), 0.999) << "the tool's z axis points down";
}

// a delta action toward a pose (the Panda's test's P-controller), gripper g
Action Toward(const XArmWorld& w, const Eigen::Vector3d& pos, const Eigen::Matrix3d& rot, double g) {
  const Pose x = w.Tcp();
  const Eigen::Vector3d dp = (pos - x.pos) / w.config().max_dpos;
  const Eigen::Vector3d rv = RotationVector(rot * x.rot.transpose()) / w.config().max_drot;
  Action a;
  for (int i = 0; i < 3; ++i) {
    a[size_t(i)] = std::clamp(dp[i], -1.0, 1.0);
    a[size_t(3 + i)] = std::clamp(rv[i], -1.0, 1.0);
  }
  a[6] = g;
  return a;
}

TEST(XArmController, DampedLeastSquaresStepIsTheNormalEquationsSolution) {
  // the fixed-order step against Eigen's LDLT of J J^T + lambda^2 I, at workspace poses and at a
  // singular Jacobian (a zero column and two equal ones), where only the damping keeps it finite
  for (int k = 0; k < 12; ++k) {
    Eigen::Matrix<double, 6, 6> jac = XArmJacobian(SomeJoints(k));
    if (k == 11) {
      jac.col(2).setZero();
      jac.col(4) = jac.col(3);
    }
    const double lambda = k % 2 ? 0.05 : 0.005;
    const DampedLeastSquares6 dls(jac, lambda);
    const Eigen::Matrix<double, 6, 6> a =
        jac * jac.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(a);
    for (int r = 0; r < 3; ++r) {
      Eigen::Matrix<double, 6, 1> b;
      for (int i = 0; i < 6; ++i) b[i] = std::sin(1.0 + 0.7 * i + 2.3 * r + 0.1 * k);
      const Eigen::Matrix<double, 6, 1> want = jac.transpose() * ldlt.solve(b), got = dls.Solve(b);
      ASSERT_TRUE(got.allFinite()) << "pose " << k;
      EXPECT_LT((got - want).norm(), 1e-9 * (1.0 + want.norm())) << "pose " << k << " rhs " << r;
    }
  }
  EXPECT_THROW(DampedLeastSquares6(XArmJacobian(SomeJoints(0)), 0.0), Error);
  EXPECT_THROW(DampedLeastSquares6(XArmJacobian(SomeJoints(0)), NAN), Error);
}

TEST(XArmController, HeldTranslationMovesAlongCommandAtSteadySpeed) {
  const Eigen::Vector3d dirs[] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0.6, 0.5, -0.4}};
  for (const Eigen::Vector3d& dir : dirs) {
    XArmWorld w;
    // from 15 cm behind the home pose, so the 30 cm stroke stays inside the xArm's reach
    const Pose home = w.Tcp();
    for (int i = 0; i < 30; ++i) w.Step(Toward(w, home.pos - 0.15 * dir.normalized(), home.rot, -1));
    const Eigen::Vector3d u = dir.normalized() * 0.5;
    const Action a = {u.x(), u.y(), u.z(), 0, 0, 0, -1};
    for (int i = 0; i < 4; ++i) w.Step(a);
    std::vector<double> speeds;
    const Eigen::Vector3d start = w.Tcp().pos;
    Eigen::Vector3d prev = start;
    for (int i = 0; i < 8; ++i) {
      w.Step(a);
      const Eigen::Vector3d now = w.Tcp().pos;
      EXPECT_LT(AngleDeg(now - prev, dir), 5.0) << "direction " << dir.transpose() << " step " << i;
      speeds.push_back((now - prev).norm() * 20.0);
      prev = now;
    }
    EXPECT_LT(AngleDeg(prev - start, dir), 5.0);
    double mean = 0;
    for (double s : speeds) mean += s / double(speeds.size());
    EXPECT_GT(mean, 0.05) << "arm barely moves";
    for (double s : speeds) EXPECT_NEAR(s, mean, 0.15 * mean) << "speed is not steady";
    EXPECT_EQ(w.Problem(), "");
  }
}

TEST(XArmController, PoseTargetReachedThroughDeltasIsHeld) {
  XArmWorld w;
  const Pose x0 = w.Tcp();
  const Eigen::Vector3d target = x0.pos + Eigen::Vector3d(0.10, -0.08, -0.06);
  const Eigen::Matrix3d target_rot = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                     Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX()).toRotationMatrix() * x0.rot;
  auto rot_err = [&]() { return Eigen::AngleAxisd(target_rot * w.Tcp().rot.transpose()).angle(); };
  for (int i = 0; i < 40; ++i) w.Step(Toward(w, target, target_rot, -1));
  int settled = -1;
  for (int i = 0; i < 20 && settled < 0; ++i) {
    w.Step(Toward(w, target, target_rot, -1));
    if ((w.Tcp().pos - target).norm() < 0.005 && rot_err() < 0.05) settled = i;
  }
  ASSERT_GE(settled, 0) << "pose error " << (w.Tcp().pos - target).norm() << " m, " << rot_err();
  // held for 1 s (20 steps) on zero deltas
  for (int i = 0; i < 20; ++i) {
    w.Step({0, 0, 0, 0, 0, 0, -1});
    EXPECT_LT((w.Tcp().pos - target).norm(), 0.005);
    EXPECT_LT(rot_err(), 0.05);
  }
}

TEST(XArmController, GripperClosesAndOpensWithinTenStepsAndStaysSymmetric) {
  XArmWorld w;
  ASSERT_NEAR(w.GripperOpening(), 2 * kFingerStroke, 1e-9);
  int closed_at = -1;
  for (int i = 0; i < 10 && closed_at < 0; ++i) {
    w.Step({0, 0, 0, 0, 0, 0, 1});
    const auto f = w.Fingers();
    EXPECT_NEAR(f[0], f[1], 1e-3) << "the fingers drift apart";
    if (w.GripperOpening() < 0.002) closed_at = i;
  }
  EXPECT_GE(closed_at, 0) << "opening " << w.GripperOpening();
  int opened_at = -1;
  for (int i = 0; i < 10 && opened_at < 0; ++i) {
    w.Step({0, 0, 0, 0, 0, 0, -1});
    if (w.GripperOpening() > 2 * kFingerStroke - 0.002) opened_at = i;
  }
  EXPECT_GE(opened_at, 0) << "opening " << w.GripperOpening();
}

TEST(XArmController, JointLimitsHoldUnderExtremeCommands) {
  const Action pushes[] = {{1, 1, 1, 1, 0, 0, 1}, {-1, -1, 1, 0, 1, 1, -1}, {0, 0, -1, -1, -1, 1, 1}, {1, 0, -1, 0, 0, -1, 1}};
  for (const Action& a : pushes) {
    XArmWorld w;
    for (int step = 0; step < 60; ++step) {
      w.Step(a);
      const ArmJoints q = w.Joints();
      for (size_t k = 0; k < 6; ++k) {
        EXPECT_GE(q[k], XArmJointTable()[k].lower - 0.02) << "joint " << k + 1;
        EXPECT_LE(q[k], XArmJointTable()[k].upper + 0.02) << "joint " << k + 1;
      }
      const auto f = w.Fingers();
      EXPECT_GE(std::min(f[0], f[1]), -0.002);
      EXPECT_LE(std::max(f[0], f[1]), kFingerStroke + 0.002);
      ASSERT_EQ(w.Problem(), "") << "step " << step;
    }
  }
}

// Picks the cube at `cube` (resting on the table) from above and lifts it 10 cm: the world
// returns with the cube in the closed gripper.
void PickCube(XArmWorld& w, int cube) {
  const Eigen::Matrix3d down = w.Tcp().rot;
  const Eigen::Vector3d c = w.BodyPose(cube).pos;
  auto go = [&](const Eigen::Vector3d& p, double g, int steps) {
    for (int i = 0; i < steps; ++i) w.Step(Toward(w, p, down, g));
  };
  go(c + Eigen::Vector3d(0, 0, 0.10), -1, 30);
  go(c + Eigen::Vector3d(0, 0, 0.005), -1, 25);
  go(c + Eigen::Vector3d(0, 0, 0.005), 1, 10);
  go(c + Eigen::Vector3d(0, 0, 0.10), 1, 20);
}

TEST(XArmGrasp, AGraspedCubeStaysInTheGripperAtFullSpeedAndFallsWhenReleased) {
  XArmWorld w;
  const int cube = w.AddBody({.name = "cube", .pos = {0.42, 0.0, 0.025}});
  for (int i = 0; i < 10; ++i) w.Step({0, 0, 0, 0, 0, 0, -1});  // settle
  EXPECT_NEAR(w.BodyPose(cube).pos.z(), 0.025, 0.002) << "the cube rests on the table";
  PickCube(w, cube);
  ASSERT_GT(w.BodyPose(cube).pos.z(), 0.08) << "the cube was not lifted";
  const double held = w.GripperOpening();
  EXPECT_NEAR(held, 0.05, 0.004) << "the pads close on the cube's 5 cm";
  // full speed in every direction: the cube keeps its place between the pads
  const Eigen::Vector3d offset = w.BodyPose(cube).pos - w.Tcp().pos;
  const Action moves[] = {{1, 0, 0, 0, 0, 0, 1}, {-1, 0, 0, 0, 0, 0, 1}, {0, 1, 0, 0, 0, 0, 1}, {0, -1, 0, 0, 0, 0, 1},
                          {0, 0, 1, 0, 0, 0, 1}, {0, 0, -1, 0, 0, 0, 1}};
  for (const Action& a : moves) {
    for (int i = 0; i < 4; ++i) {
      w.Step(a);
      const Eigen::Vector3d now = w.BodyPose(cube).pos - w.Tcp().pos;
      EXPECT_LT((now - offset).norm(), 0.005) << "the cube slips: move " << a[0] << " " << a[1] << " " << a[2];
    }
  }
  EXPECT_NEAR(w.GripperOpening(), held, 0.003);
  // released above the table, it falls and comes to rest on it
  const double z_release = w.BodyPose(cube).pos.z();
  ASSERT_GT(z_release, 0.06);
  for (int i = 0; i < 20; ++i) w.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_NEAR(w.BodyPose(cube).pos.z(), 0.025, 0.003) << "released at z " << z_release;
  EXPECT_EQ(w.Problem(), "");
}

// a fixed episode (pick, carry, release) and the state after every control step
std::vector<double> Episode(double yaw = 0.1) {
  XArmWorld w;
  const int cube = w.AddBody({.name = "cube", .pos = {0.40, 0.05, 0.025}, .yaw = yaw});
  w.AddBody({.name = "other", .pos = {0.35, -0.12, 0.025}, .yaw = -0.3});
  PickCube(w, cube);
  std::vector<double> trace;
  for (int i = 0; i < 20; ++i) {
    w.Step({0.4 * std::sin(0.3 * i), -0.5, 0.2 * std::cos(0.5 * i), 0.1, -0.1, 0.2, i < 15 ? 1.0 : -1.0});
    const std::vector<double> s = w.StateVector();
    trace.insert(trace.end(), s.begin(), s.end());
  }
  return trace;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(XArmDeterminism, TheSameEpisodeGivesTheSameBitsOnRerunsAndOnTwoThreads) {
  const std::vector<double> first = Episode();
  EXPECT_TRUE(SameBits(first, Episode())) << "a rerun differs";
  std::vector<double> a, b;
  std::thread ta([&] { a = Episode(); });
  std::thread tb([&] { b = Episode(); });
  ta.join();
  tb.join();
  EXPECT_TRUE(SameBits(first, a)) << "thread 1 differs";
  EXPECT_TRUE(SameBits(first, b)) << "thread 2 differs";
  // and an episode whose cube starts turned by 1e-9 rad more differs (the comparison can fail)
  EXPECT_FALSE(SameBits(first, Episode(0.1 + 1e-9)));
}

TEST(XArmWorld, BadInputIsAnError) {
  EXPECT_THROW(XArmWorld(XArmConfig{.physics_hz = 0}), Error);
  EXPECT_THROW(XArmWorld(XArmConfig{.physics_hz = 510}), Error);  // not a multiple of 20 Hz
  EXPECT_THROW(XArmWorld(XArmConfig{.dls_lambda = 0}), Error);
  XArmWorld w;
  EXPECT_THROW(w.AddBody({.name = "flat", .half_extents = {0.02, 0.0, 0.02}}), Error);
  EXPECT_THROW(w.Step({NAN, 0, 0, 0, 0, 0, 0}), Error);
}

}  // namespace
}  // namespace fdb::sim::bullet
