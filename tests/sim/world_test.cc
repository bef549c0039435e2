#include "sim/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/controller.h"
#include "sim/registry.h"
#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

using ::testing::HasSubstr;

class WorldTest : public testing::MujocoTest {};

TEST_F(WorldTest, PandaLoadsWithoutWarningsAndHasTheReferenceChain) {
  ModelPtr m = LoadModel(AssetPath("robots/panda.xml"));
  EXPECT_EQ(m->nq, 9);  // 7 arm joints + 2 fingers
  PandaIndex idx = PandaIndex::Find(m.get());
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * mj_name2id(m.get(), mjOBJ_JOINT, "joint4") + 1], -0.0698);
  EXPECT_DOUBLE_EQ(idx.torque_limit[0], 87.0);
  EXPECT_DOUBLE_EQ(idx.torque_limit[6], 12.0);
  EXPECT_NEAR(m->body_mass[mj_name2id(m.get(), mjOBJ_BODY, "link1")], 4.97, 1e-9);
  // the tool-centre point at home: in front of the base, pointing down
  DataPtr d = MakeData(m.get());
  SetArmJoints(m.get(), d.get(), idx, kLiberoHome);
  mj_forward(m.get(), d.get());
  const double* z = d->site_xmat + 9 * idx.grip_site;
  EXPECT_LT(z[8], -0.99);  // site z axis points down
  EXPECT_GT(d->site_xpos[3 * idx.grip_site], 0.3);
}

TEST_F(WorldTest, EveryRegisteredSceneLoadsWithoutWarnings) {
  for (const std::string& suite : Suites()) {
    for (const auto& task : SuiteTasks(suite)) {
      if (task->Engine() != "mujoco") continue;  // tests/bullet/ checks the xArm's
      Scene scene(*task);
      Env env(scene);
      env.Reset(1);
      for (int i = 0; i < 5; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
      EXPECT_EQ(FirstWarning(env.data()), "") << task->Name();
    }
  }
}

TEST_F(WorldTest, MissingFileAndBadXmlGiveClearErrors) {
  try {
    LoadModel("/nonexistent/scene.xml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.xml"));
  }
  try {
    LoadModelFromString("<mujoco><worldbody><geom type='box'/></worldbody>");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot load MJCF"));
  }
  EXPECT_THROW(SuiteTasks("libero99"), Error);
}

TEST_F(WorldTest, SimulationWarningIsReported) {
  ModelPtr m = LoadModelFromString(
      "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>");
  DataPtr d = MakeData(m.get());
  d->qvel[0] = std::nan("");
  int before = WarningCount();
  mj_step(m.get(), d.get());
  EXPECT_EQ(FirstWarning(d.get()), "badqvel");
  EXPECT_GT(WarningCount(), before);
  // this test provoked the warning on purpose: reset the fixture's baseline
  SetUp();
}

}  // namespace
}  // namespace fdb::sim
