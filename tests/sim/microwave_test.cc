// LIBERO-10 task 9's microwave (assets/fixtures/libero/microwave.xml): the door starts open in
// LIBERO's range, stays where it is left, stops at its closed limit, and the goal needs both
// the mug in the heating region and the door closed.
#include <gtest/gtest.h>

#include <memory>

#include "sim/predicates.h"
#include "sim/registry.h"
#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

class MicrowaveTest : public testing::MujocoTest {
 protected:
  static void SetUpTestSuite() {
    for (auto& t : SuiteTasks("libero10")) {
      if (t->Id() == 9) task_ = std::move(t);
    }
    ASSERT_NE(task_, nullptr);
    scene_ = std::make_unique<Scene>(*task_);
  }
  static void TearDownTestSuite() {
    scene_.reset();
    task_.reset();
  }
  static double Door(const mjData* d) {
    return d->qpos[scene_->model()->jnt_qposadr[scene_->joint("microwave_door_joint")]];
  }
  static void SetDoor(mjData* d, double q) {
    const mjModel* m = scene_->model();
    const int j = scene_->joint("microwave_door_joint");
    d->qpos[m->jnt_qposadr[j]] = q;
    d->qvel[m->jnt_dofadr[j]] = 0;
  }
  static std::unique_ptr<Task> task_;
  static std::unique_ptr<Scene> scene_;
};
std::unique_ptr<Task> MicrowaveTest::task_;
std::unique_ptr<Scene> MicrowaveTest::scene_;

TEST_F(MicrowaveTest, DoorStartsOpenInLiberosRangeAndStaysThere) {
  Env env(*scene_);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env.Reset(seed);
    const double q0 = Door(env.data());
    EXPECT_GE(q0, -2.094 - 1e-3) << "seed " << seed;
    EXPECT_LE(q0, -1.3 + 1e-3) << "seed " << seed;
    EXPECT_FALSE(env.Success()) << "seed " << seed;
    // the hinge's friction holds it while the arm stands still
    for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
    EXPECT_NEAR(Door(env.data()), q0, 0.01) << "seed " << seed;
  }
}

TEST_F(MicrowaveTest, GoalNeedsTheMugInsideAndTheDoorClosed) {
  Env env(*scene_);
  env.Reset(3);
  mjData* d = env.mutable_data();
  MjSceneQuery q(*scene_, d);
  const Eigen::Vector3d heating = q.SitePos("microwave_heating");
  const double floor = q.TableTop() + 0.008;  // the microwave's floor
  // the mug standing inside, the door still open: not yet
  SetFreeBodyPose(*scene_, d, "white_yellow_mug", {heating.x(), heating.y(), floor + 0.051}, 0);
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_TRUE(In(q, "white_yellow_mug", "microwave_heating"));
  EXPECT_FALSE(env.Success());
  // closed (the joint limit holds it at 0): done
  SetDoor(d, 0.0);
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_GT(Door(d), -0.005);
  EXPECT_LT(Door(d), 0.005);
  EXPECT_TRUE(env.Success());
  // just ajar is open enough to fail the goal
  SetDoor(d, -0.05);
  for (int i = 0; i < 5; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_FALSE(env.Success());
  // the mug on the table in front of the microwave does not count
  SetDoor(d, 0.0);
  SetFreeBodyPose(*scene_, d, "white_yellow_mug",
                  {heating.x() - 0.22, heating.y(), q.TableTop() + 0.051}, 0);
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_FALSE(In(q, "white_yellow_mug", "microwave_heating"));
  EXPECT_FALSE(env.Success());
}

TEST_F(MicrowaveTest, ClosedDoorTurnsOnlyOutward) {
  const mjModel* m = scene_->model();
  const int j = scene_->joint("microwave_door_joint");
  EXPECT_NEAR(m->jnt_range[2 * j], -2.094, 1e-9);
  EXPECT_NEAR(m->jnt_range[2 * j + 1], 0.0, 1e-9);
  // opening (q < 0) swings the door's free end toward the robot (-x: the microwave faces it)
  Env env(*scene_);
  env.Reset(0);
  mjData* d = env.mutable_data();
  MjSceneQuery q(*scene_, d);
  SetDoor(d, 0.0);
  mj_forward(m, d);
  const Eigen::Vector3d closed = q.SitePos("microwave_door_push");
  SetDoor(d, -0.5);
  mj_forward(m, d);
  EXPECT_LT(q.SitePos("microwave_door_push").x(), closed.x() - 0.05);
}

}  // namespace
}  // namespace fdb::sim
