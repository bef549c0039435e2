#include "sim/controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

using testing::Libero0Scene;

class ControllerTest : public testing::MujocoTest {
 protected:
  void SetUp() override {
    MujocoTest::SetUp();
    env_ = std::make_unique<Env>(Libero0Scene());
    env_->Reset(7);
  }
  Eigen::Vector3d Ee() const { return env_->Observe().ee_pos; }
  Eigen::Matrix3d EeRot() const { return env_->Observe().ee_rot; }
  std::unique_ptr<Env> env_;
};

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST_F(ControllerTest, HeldTranslationMovesAlongCommandAtSteadySpeed) {
  const Eigen::Vector3d dirs[] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0.6, 0.5, -0.4}};
  for (const Eigen::Vector3d& dir : dirs) {
    env_->Reset(7);
    const Eigen::Vector3d u = dir.normalized() * 0.6;
    const Action a = {u.x(), u.y(), u.z(), 0, 0, 0, -1};
    // let the arm come up to speed, then measure per-step displacements
    for (int i = 0; i < 4; ++i) env_->Step(a);
    std::vector<double> speeds;
    Eigen::Vector3d start = Ee(), prev = start;
    for (int i = 0; i < 8; ++i) {
      env_->Step(a);
      Eigen::Vector3d now = Ee();
      EXPECT_LT(AngleDeg(now - prev, dir), 5.0) << "direction " << dir.transpose() << " step " << i;
      speeds.push_back((now - prev).norm() * 20.0);
      prev = now;
    }
    EXPECT_LT(AngleDeg(prev - start, dir), 5.0);
    double mean = 0;
    for (double s : speeds) mean += s / speeds.size();
    EXPECT_GT(mean, 0.05) << "arm barely moves";
    for (double s : speeds) EXPECT_NEAR(s, mean, 0.15 * mean) << "speed is not steady";
  }
}

TEST_F(ControllerTest, PoseTargetReachedThroughDeltasIsHeld) {
  const Eigen::Vector3d target = Ee() + Eigen::Vector3d(0.10, -0.08, -0.06);
  const Eigen::Matrix3d target_rot =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX()).toRotationMatrix() * EeRot();
  auto delta_action = [&]() {
    const Eigen::Vector3d dp = (target - Ee()) / 0.05;
    const Eigen::AngleAxisd dr(target_rot * EeRot().transpose());
    const Eigen::Vector3d rv = dr.axis() * dr.angle() / 0.5;
    Action a;
    for (int i = 0; i < 3; ++i) {
      a[i] = std::clamp(dp[i], -1.0, 1.0);
      a[3 + i] = std::clamp(rv[i], -1.0, 1.0);
    }
    a[6] = -1;
    return a;
  };
  auto rot_err = [&]() { return Eigen::AngleAxisd(target_rot * EeRot().transpose()).angle(); };
  // approach with deltas, then at most 1 s (20 steps) of settling
  for (int i = 0; i < 40; ++i) env_->Step(delta_action());
  int settled = -1;
  for (int i = 0; i < 20 && settled < 0; ++i) {
    env_->Step(delta_action());
    if ((Ee() - target).norm() < 0.005 && rot_err() < 0.05) settled = i;
  }
  ASSERT_GE(settled, 0) << "pose error " << (Ee() - target).norm() << " m, " << rot_err();
  // held: zero deltas keep the pose
  for (int i = 0; i < 20; ++i) {
    env_->Step({0, 0, 0, 0, 0, 0, -1});
    EXPECT_LT((Ee() - target).norm(), 0.005);
    EXPECT_LT(rot_err(), 0.05);
  }
}

TEST_F(ControllerTest, GripperClosesAndOpensWithinTenSteps) {
  ASSERT_GT(env_->Observe().gripper_opening, 0.075);
  int closed_at = -1;
  for (int i = 0; i < 10 && closed_at < 0; ++i) {
    env_->Step({0, 0, 0, 0, 0, 0, 1});
    if (env_->Observe().gripper_opening < 0.002) closed_at = i;
  }
  EXPECT_GE(closed_at, 0) << "opening " << env_->Observe().gripper_opening;
  int opened_at = -1;
  for (int i = 0; i < 10 && opened_at < 0; ++i) {
    env_->Step({0, 0, 0, 0, 0, 0, -1});
    if (env_->Observe().gripper_opening > 0.078) opened_at = i;
  }
  EXPECT_GE(opened_at, 0) << "opening " << env_->Observe().gripper_opening;
}

TEST_F(ControllerTest, JointLimitsHoldUnderExtremeCommands) {
  const mjModel* m = env_->model();
  const PandaIndex& idx = Libero0Scene().panda();
  const Action pushes[] = {{1, 1, 1, 1, 0, 0, 1}, {-1, -1, 1, 0, 1, 1, -1}, {0, 0, -1, -1, -1, 1, 1}};
  for (const Action& a : pushes) {
    env_->Reset(3);
    for (int step = 0; step < 60; ++step) {
      env_->Step(a);
      for (int k = 0; k < 7; ++k) {
        int jnt = mj_name2id(m, mjOBJ_JOINT, ("joint" + std::to_string(k + 1)).c_str());
        const double q = env_->data()->qpos[idx.qpos[k]];
        EXPECT_GE(q, m->jnt_range[2 * jnt] - 0.02) << "joint " << k + 1;
        EXPECT_LE(q, m->jnt_range[2 * jnt + 1] + 0.02) << "joint " << k + 1;
      }
    }
  }
}

TEST_F(ControllerTest, IkReachesAReachablePose) {
  const mjModel* m = env_->model();
  DataPtr scratch = MakeData(m);
  std::array<double, 7> q = kLiberoHome;
  const Eigen::Vector3d start = Ee();
  const double target[3] = {start.x() + 0.05, start.y() + 0.1, start.z() - 0.1};
  const double* rot = env_->data()->site_xmat + 9 * Libero0Scene().panda().grip_site;
  EXPECT_LT(SolveIk(m, scratch.get(), Libero0Scene().panda(), target, rot, q), 1e-3);
}

}  // namespace
}  // namespace fdb::sim
