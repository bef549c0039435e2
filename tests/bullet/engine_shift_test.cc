// The CUBE suite on both engines (issue 17's engine shift): one spec per task, built by Bullet
// (cube) and generated as MJCF for MuJoCo (cube-mujoco), in the same world coordinates.
#include <gtest/gtest.h>

#include <gmock/gmock.h>

#include "core/error.h"
#include "sim/bullet/spec_task.h"
#include "sim/env.h"
#include "sim/registry.h"

namespace fdb::sim::bullet {
namespace {

using ::testing::HasSubstr;

TEST(EngineShift, TheMujocoSceneHoldsTheSpecsBodiesAndSitesWhereBulletPutsThem) {
  const std::vector<XArmTaskSpec> specs = CubeSpecs();
  const auto bullet = SuiteTasks("cube"), mujoco = SuiteTasks("cube-mujoco");
  ASSERT_EQ(bullet.size(), specs.size());
  ASSERT_EQ(mujoco.size(), specs.size());
  for (size_t t = 0; t < specs.size(); ++t) {
    const Task& mt = *mujoco[t];
    EXPECT_EQ(mt.Engine(), "mujoco");
    EXPECT_EQ(mt.Suite(), "cube-mujoco");
    // the same task: name, instruction, objects, plan, step cap
    EXPECT_EQ(mt.Name(), bullet[t]->Name());
    EXPECT_EQ(mt.Instruction(), bullet[t]->Instruction());
    EXPECT_EQ(mt.Objects(), bullet[t]->Objects());
    EXPECT_EQ(mt.MaxSteps(), bullet[t]->MaxSteps());
    ASSERT_EQ(mt.Plan().size(), bullet[t]->Plan().size());
    for (size_t g = 0; g < mt.Plan().size(); ++g) EXPECT_EQ(mt.Plan()[g].target, bullet[t]->Plan()[g].target);

    Scene scene(mt);
    const mjModel* m = scene.model();
    EXPECT_EQ(scene.table_top(), 0.0);  // the Bullet table's top
    EXPECT_EQ(scene.workspace_origin(), dynamic_cast<const XArmTask&>(*bullet[t]).WorkspaceOrigin());
    for (const BodySpec& b : specs[t].bodies) {
      const int id = scene.body(b.name);
      EXPECT_NEAR(m->body_subtreemass[id], b.mass, 1e-9) << b.name;
      EXPECT_EQ(m->body_geomnum[id], b.parts.empty() ? 1 : int(b.parts.size())) << b.name;
    }
    for (const SiteSpec& s : specs[t].sites) {
      const int id = scene.site(s.name);
      EXPECT_EQ(m->site_bodyid[id], scene.body(s.body)) << s.name;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(m->site_size[3 * id + k], s.half_extents[k], 1e-12) << s.name;
        EXPECT_NEAR(m->site_pos[3 * id + k], s.offset[k], 1e-12) << s.name;
      }
    }
    // a start puts every placed body in its region in world coordinates, on the table
    Env env(scene);
    env.Reset(7);
    MjSceneQuery q(scene, env.data());
    for (const Placement& p : mt.Placements()) {
      const Eigen::Vector3d pos = q.BodyPos(p.body);
      EXPECT_GE(pos.x(), 0.40 + p.region.xmin - 1e-9) << p.body;
      EXPECT_LE(pos.x(), 0.40 + p.region.xmax + 1e-9) << p.body;
      EXPECT_NEAR(pos.z(), p.half_height, 0.005) << p.body;
    }
  }
}

TEST(EngineShift, ASpecWhoseSiteHasNoBodyIsRefusedNamingIt) {
  XArmTaskSpec spec = CubeSpecs().front();
  spec.sites.push_back({"shelf_top", "shelf", {0, 0, 0}, {0.1, 0.1, 0.01}});
  try {
    SpecMjcf(spec);
    FAIL() << "a site on a missing body was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'shelf_top' is on 'shelf'"));
  }
  spec = CubeSpecs().front();
  spec.bodies[1].mass = 0;
  EXPECT_THROW(SpecMjcf(spec), Error);
}

}  // namespace
}  // namespace fdb::sim::bullet
