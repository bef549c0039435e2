#include "sim/task.h"

#include <gtest/gtest.h>

#include <set>

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "sim/init_states.h"
#include "sim/predicates.h"
#include "sim/registry.h"
#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

using testing::Libero0;
using testing::Libero0Scene;

class TaskTest : public testing::MujocoTest {};

TEST_F(TaskTest, InitialStatesLieInTheirRegionsAndTheGoalIsFalse) {
  Env env(Libero0Scene());
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env.Reset(seed);
    MjSceneQuery q(Libero0Scene(), env.data());
    EXPECT_FALSE(env.Success()) << "seed " << seed;
    for (const Placement& p : Libero0().Placements()) {
      const Eigen::Vector3d pos = q.BodyPos(p.body);
      // settling may nudge an object by a few millimetres
      EXPECT_GE(pos.x(), p.region.xmin - 0.01) << p.body << " seed " << seed;
      EXPECT_LE(pos.x(), p.region.xmax + 0.01) << p.body << " seed " << seed;
      EXPECT_GE(pos.y(), p.region.ymin - 0.01) << p.body << " seed " << seed;
      EXPECT_LE(pos.y(), p.region.ymax + 0.01) << p.body << " seed " << seed;
      EXPECT_LT(pos.z(), q.TableTop() + 0.1) << p.body << " is not resting on the table";
    }
  }
}

TEST_F(TaskTest, StoredInitialStatesRoundTripAndBadFilesFailNamingTheFile) {
  const Scene& scene = Libero0Scene();
  const InitStates s = SampleInitStates(scene, {1, 2, 3});
  ASSERT_EQ(s.count(), 3);
  const std::string text = InitStatesToJson(s, Libero0());
  const InitStates back = InitStatesFromJson(text, scene, "x.json");
  EXPECT_EQ(back.qpos, s.qpos);  // full-precision doubles survive JSON
  EXPECT_EQ(back.ctrl, s.ctrl);
  // applying a stored state gives the sampled state exactly
  DataPtr d = MakeData(scene.model());
  ApplyInitState(scene, d.get(), back, 2);
  for (int i = 0; i < scene.model()->nq; ++i) EXPECT_EQ(d->qpos[i], s.qpos[2][size_t(i)]);
  auto expect_error = [&](nlohmann::json j, const std::string& what) {
    try {
      InitStatesFromJson(j.dump(), scene, "bad.json");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("bad.json")) << what;
      EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
    }
  };
  const nlohmann::json good = nlohmann::json::parse(text);
  auto with = [&](const std::string& key, nlohmann::json v) {
    nlohmann::json j = good;
    j[key] = v;
    return j;
  };
  expect_error(with("nq", s.nq + 1), "nq");
  expect_error(with("task", "other_task"), "expected libero10/");
  expect_error(with("format_version", 9), "format_version");
  nlohmann::json short_state = good;
  short_state["qpos"][1].erase(0);
  expect_error(short_state, "state 1");
  nlohmann::json missing = good;
  missing.erase("ctrl");
  expect_error(missing, "bad field");
  EXPECT_THROW(InitStatesFromJson("{not json", scene, "bad.json"), Error);
}

TEST_F(TaskTest, SameSeedSameInitialStateDifferentSeedDifferent) {
  Env a(Libero0Scene()), b(Libero0Scene());
  a.Reset(11);
  b.Reset(11);
  for (int i = 0; i < Libero0Scene().model()->nq; ++i) {
    EXPECT_EQ(a.data()->qpos[i], b.data()->qpos[i]);
  }
  b.Reset(12);
  MjSceneQuery qa(Libero0Scene(), a.data()), qb(Libero0Scene(), b.data());
  EXPECT_GT((qa.BodyPos("alphabet_soup") - qb.BodyPos("alphabet_soup")).norm(), 1e-4);
}

TEST_F(TaskTest, InBasketHoldsOnlyForObjectsInsideTheContainRegion) {
  Env env(Libero0Scene());
  env.Reset(5);
  mjData* d = env.mutable_data();
  MjSceneQuery q(Libero0Scene(), d);
  const Eigen::Vector3d basket = q.BodyPos("basket");
  EXPECT_FALSE(In(q, "alphabet_soup", "basket_contain"));
  // drop both cans into the basket: the goal holds once they rest inside
  SetFreeBodyPose(Libero0Scene(), d, "alphabet_soup", basket + Eigen::Vector3d(-0.03, 0, 0.06), 0);
  SetFreeBodyPose(Libero0Scene(), d, "tomato_sauce", basket + Eigen::Vector3d(0.035, 0, 0.06), 0);
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_TRUE(In(q, "alphabet_soup", "basket_contain"));
  EXPECT_TRUE(In(q, "tomato_sauce", "basket_contain"));
  EXPECT_TRUE(env.Success());
  // one can resting beside the basket breaks the conjunction
  SetFreeBodyPose(Libero0Scene(), d, "tomato_sauce", basket + Eigen::Vector3d(0, -0.13, 0.04), 0);
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_FALSE(In(q, "tomato_sauce", "basket_contain"));
  EXPECT_FALSE(env.Success());
}

TEST_F(TaskTest, RegistryListsTaskZeroFirstWithItsInstruction) {
  auto tasks = SuiteTasks("libero10");
  ASSERT_FALSE(tasks.empty());
  EXPECT_EQ(tasks[0]->Id(), 0);
  EXPECT_EQ(tasks[0]->Instruction(), "put both the alphabet soup and the tomato sauce in the basket");
  EXPECT_EQ(tasks[0]->MaxSteps(), 520);
  // suite order: ids strictly increasing, names unique
  std::set<std::string> names;
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(tasks[i]->Id(), tasks[i - 1]->Id());
    }
    EXPECT_TRUE(names.insert(tasks[i]->Name()).second) << tasks[i]->Name();
  }
}

}  // namespace
}  // namespace fdb::sim
