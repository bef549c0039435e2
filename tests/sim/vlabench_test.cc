// The VLABench primitive suite: scenes load without warnings, the goal is false at every
// sampled initial state (all variants drawn), the instruction names the drawn target, and
// each goal holds in a state built to satisfy it (and not in near misses). Scripted
// episodes are run by `fdbench collect --suite vlabench --policy scripted` (the skills live
// in fdb::policies, which sim_test does not link).
#include <gtest/gtest.h>

#include <set>

#include "sim/registry.h"
#include "sim/tasks/vlabench/registry.h"
#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

using vlabench::VlaTask;

class VlabenchTest : public testing::MujocoTest {
 protected:
  static const std::vector<std::unique_ptr<Task>>& Tasks() {
    static const auto* tasks = new std::vector<std::unique_ptr<Task>>(SuiteTasks("vlabench"));
    return *tasks;
  }
  // the first seed whose episode draws `variant`
  static uint64_t SeedFor(const Task& task, int variant) {
    for (uint64_t seed = 0;; ++seed) {
      if (EpisodeVariant(task, seed) == variant) return seed;
    }
  }
};

TEST_F(VlabenchTest, SuiteListsTheTenPrimitiveTasksInOrder) {
  const std::vector<std::string> names = {
      "select_fruit", "select_toy",     "select_book",     "select_drink",  "select_chemistry_tube",
      "select_poker", "select_mahjong", "select_painting", "add_condiment", "insert_flower"};
  ASSERT_EQ(Tasks().size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(Tasks()[i]->Name(), names[i]);
    EXPECT_EQ(Tasks()[i]->Id(), static_cast<int>(i));
    EXPECT_EQ(Tasks()[i]->Suite(), "vlabench");
    EXPECT_EQ(Tasks()[i]->ControlHz(), 10);
    const bool short_task = names[i] == "select_poker" || names[i] == "select_painting";
    EXPECT_EQ(Tasks()[i]->MaxSteps(), short_task ? 100 : 200);
  }
}

TEST_F(VlabenchTest, GoalIsFalseAtInitialStatesOfEveryVariantAndInstructionNamesTheTarget) {
  for (const auto& task : Tasks()) {
    Scene scene(*task);
    Env env(scene);
    const auto& vla = dynamic_cast<const VlaTask&>(*task);
    std::set<int> variants;
    for (uint64_t seed = 0; seed < 200; ++seed) {
      if (seed >= 20 && static_cast<int>(variants.size()) == task->NumVariants()) break;
      env.Reset(seed);
      variants.insert(env.variant());
      EXPECT_FALSE(env.Success()) << task->Name() << " seed " << seed;
      for (int i = 0; i < 3; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
      EXPECT_FALSE(env.Success()) << task->Name() << " seed " << seed << " after no-ops";
      EXPECT_EQ(FirstWarning(env.data()), "") << task->Name() << " seed " << seed;
      const Observation obs = env.Observe();
      ASSERT_NE(obs.instruction, nullptr);
      EXPECT_EQ(*obs.instruction, env.instruction());
      EXPECT_EQ(obs.variant, env.variant());
      EXPECT_NE(env.instruction().find(vla.TargetName(env.variant())), std::string::npos)
          << env.instruction();
      EXPECT_EQ(task->Plan(env.variant()).front().object, vla.Target(env.variant()));
    }
    EXPECT_EQ(static_cast<int>(variants.size()), task->NumVariants()) << task->Name();
  }
}

// Moves a free body to pos with orientation quat (w x y z) and recomputes the kinematics.
void Teleport(const Scene& scene, mjData* d, const std::string& body, const Eigen::Vector3d& pos,
              const Eigen::Quaterniond& quat = Eigen::Quaterniond::Identity()) {
  SetFreeBodyPose(scene, d, body, pos, 0.0);
  mjtNum* q = d->qpos + scene.model()->jnt_qposadr[scene.model()->body_jntadr[scene.body(body)]];
  q[3] = quat.w(), q[4] = quat.x(), q[5] = quat.y(), q[6] = quat.z();
  mj_forward(scene.model(), d);
}

TEST_F(VlabenchTest, GoalsHoldInStatesBuiltToSatisfyThem) {
  for (const auto& task : Tasks()) {
    Scene scene(*task);
    Env env(scene);
    for (int v = 0; v < task->NumVariants(); ++v) {
      env.Reset(SeedFor(*task, v));
      ASSERT_EQ(env.variant(), v);
      mjData* d = env.mutable_data();
      MjSceneQuery q(scene, d);
      const Subgoal goal = task->Plan(v).front();
      const std::string& obj = goal.object;
      const std::string& name = task->Name();
      SCOPED_TRACE(name + " variant " + std::to_string(v) + " " + obj);
      if (goal.skill == Skill::kPickPlace) {
        // dropped into the target region, it settles there
        const Eigen::Vector3d site = q.SitePos(goal.target);
        const double floor = site.z() - q.SiteSize(goal.target).z();
        Teleport(scene, d, obj, {site.x(), site.y(), floor + 0.045});
        for (int i = 0; i < 10; ++i) env.Step({0, 0, 0, 0, 0, 0, -1});
        EXPECT_TRUE(env.Success());
      } else if (goal.skill == Skill::kTakeOut) {
        const Eigen::Vector3d p = q.BodyPos(obj);
        Teleport(scene, d, obj, p + Eigen::Vector3d(0, 0, 0.05));
        EXPECT_FALSE(env.Success()) << "5 cm up is still inside";
        Teleport(scene, d, obj, p + Eigen::Vector3d(0, 0, 0.3));
        EXPECT_TRUE(env.Success());
      } else if (goal.skill == Skill::kPickUp) {
        // lifted without a touch is not enough
        Teleport(scene, d, obj, q.BodyPos(obj) + Eigen::Vector3d(0, 0, 0.3));
        EXPECT_FALSE(env.Success());
      } else if (goal.skill == Skill::kPress) {
        // pushed down without the robot touching it does not count
        d->qpos[scene.model()->jnt_qposadr[scene.joint(goal.joint)]] = -0.006;
        mj_forward(scene.model(), d);
        EXPECT_FALSE(env.Success());
      } else if (goal.skill == Skill::kPour) {
        const Eigen::Vector3d pan = q.SitePos(goal.target);
        const Eigen::Quaterniond tip(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()));
        const Eigen::Quaterniond flip(Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitY()));
        Teleport(scene, d, obj, pan + Eigen::Vector3d(0, 0, 0.1), flip);
        EXPECT_FALSE(env.Success()) << "the top is above the bottom";
        Teleport(scene, d, obj, pan + Eigen::Vector3d(0.3, 0, 0.1), tip);
        EXPECT_FALSE(env.Success()) << "tipped beside the pan";
        Teleport(scene, d, obj, pan + Eigen::Vector3d(0, 0, 0.1), tip);
        EXPECT_TRUE(env.Success());
      } else if (goal.skill == Skill::kInsert) {
        const Eigen::Vector3d site = q.SitePos(goal.target);
        const double floor = site.z() - q.SiteSize(goal.target).z();
        Teleport(scene, d, obj, {site.x() + 0.12, site.y(), floor + 0.15});
        EXPECT_FALSE(env.Success()) << "beside the vase";
        Teleport(scene, d, obj, {site.x(), site.y(), floor + 0.14});
        EXPECT_TRUE(env.Success());
      } else {
        ADD_FAILURE() << "unexpected skill " << SkillName(goal.skill);
      }
    }
  }
}

TEST_F(VlabenchTest, PaintingNeedsMoreThanTenConsecutivePressedSteps) {
  const Task& task = *Tasks()[7];
  Scene scene(task);
  Env env(scene);
  env.Reset(SeedFor(task, 0));
  EpisodeState s = env.episode_state();
  MjSceneQuery q(scene, env.data());
  // the counter advances only while pressed; unpressed steps reset it
  for (int i = 0; i < 30; ++i) task.Update(q, &s);
  EXPECT_EQ(s.counters[0], 0);
  s.counters[0] = 11;
  EXPECT_TRUE(task.Success(q, s));
  s.counters[0] = 10;
  EXPECT_FALSE(task.Success(q, s));
}

TEST_F(VlabenchTest, VariantTaskAnswersForItsVariant) {
  const Task& task = *Tasks()[0];
  for (int v = 0; v < task.NumVariants(); ++v) {
    const VariantTask bound(task, v);
    EXPECT_EQ(bound.Instruction(), task.Instruction(v));
    EXPECT_EQ(bound.Plan().front().object, task.Plan(v).front().object);
    EXPECT_EQ(bound.Name(), task.Name());
  }
}

}  // namespace
}  // namespace fdb::sim
