// Sweep over every registered task of every suite (STYLE.md 3): it loads without MuJoCo
// warnings, its 50 stored initial states lie in their regions with the goal false, and the scripted
// expert reaches the goal, which still holds once the robot lets go and waits.
#include <gtest/gtest.h>

#include <ostream>

#include "bench/collect.h"
#include "policies/scripted.h"
#include "sim/bullet/xarm_env.h"
#include "sim/env.h"
#include "sim/init_states.h"
#include "sim/registry.h"
#include "sim/world.h"

namespace fdb::bench {
namespace {

struct SweepCase {
  std::string suite;
  int id;
};

void PrintTo(const SweepCase& c, std::ostream* os) { *os << c.suite << " task " << c.id; }

std::vector<SweepCase> AllTasks() {
  std::vector<SweepCase> cases;
  for (const std::string& suite : sim::Suites()) {
    for (const auto& t : sim::SuiteTasks(suite))
      if (t->Engine() == "mujoco") cases.push_back({suite, t->Id()});  // tests/bullet/ sweeps the xArm's
  }
  return cases;
}

class TaskSweep : public ::testing::TestWithParam<SweepCase> {
 protected:
  void SetUp() override {
    sim::InstallWarningCounter();
    warnings_ = sim::WarningCount();
    for (auto& t : sim::SuiteTasks(GetParam().suite)) {
      if (t->Id() == GetParam().id) task_ = std::move(t);
    }
    ASSERT_NE(task_, nullptr);
    scene_ = std::make_unique<sim::Scene>(*task_);
  }
  void TearDown() override {
    EXPECT_EQ(sim::WarningCount(), warnings_) << "MuJoCo warned: " << sim::LastWarning();
  }
  std::unique_ptr<sim::Task> task_;
  std::unique_ptr<sim::Scene> scene_;
  int warnings_ = 0;
};

TEST_P(TaskSweep, FiftyStoredInitialStatesAreSeedZerosSamples) {
  // the suite ships 50 starts per task; they are exactly what sampling with collection seed 0
  // gives (so `fdbench init-states` regenerates the committed files bit for bit)
  sim::Env env(*scene_);
  const sim::InitStates* stored = env.init_states();
  ASSERT_NE(stored, nullptr) << "no " << sim::InitStatesFile(*task_);
  ASSERT_EQ(stored->count(), 50);
  EXPECT_EQ(stored->seed, 0u);
  std::vector<uint64_t> seeds;
  for (int k = 0; k < 50; k += 7) seeds.push_back(EpisodeSeed(0, task_->Suite(), task_->Name(), k));
  const sim::InitStates fresh = sim::SampleInitStates(*scene_, seeds);
  for (size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_EQ(fresh.qpos[i], stored->qpos[7 * i]) << "state " << 7 * i;
    EXPECT_EQ(fresh.ctrl[i], stored->ctrl[7 * i]) << "state " << 7 * i;
  }
  // Reset(seed, k) starts from stored state k whatever the seed; past the count it samples
  env.Reset(12345, 3);
  sim::Env env2(*scene_);
  env2.Reset(EpisodeSeed(0, task_->Suite(), task_->Name(), 3));
  for (int i = 0; i < scene_->model()->nq; ++i) EXPECT_EQ(env.data()->qpos[i], env2.data()->qpos[i]);
  env.Reset(12345, 50);
  env2.Reset(12345);
  for (int i = 0; i < scene_->model()->nq; ++i) EXPECT_EQ(env.data()->qpos[i], env2.data()->qpos[i]);
}

TEST_P(TaskSweep, InitialStatesAreInTheirRegionsWithTheGoalFalse) {
  sim::Env env(*scene_);
  ASSERT_NE(env.init_states(), nullptr);
  for (int k = 0; k < env.init_states()->count(); ++k) {  // every stored start
    env.Reset(EpisodeSeed(0, task_->Suite(), task_->Name(), k), k);
    EXPECT_FALSE(env.Success()) << task_->Name() << " stored state " << k;
    sim::MjSceneQuery q(*scene_, env.data());
    for (const sim::Placement& p : task_->Placements()) {
      const Eigen::Vector3d pos = q.BodyPos(p.body);
      const Eigen::Vector2d o = scene_->workspace_origin();
      EXPECT_GE(pos.x(), o.x() + p.region.xmin - 0.01) << p.body;
      EXPECT_LE(pos.x(), o.x() + p.region.xmax + 0.01) << p.body;
      EXPECT_GE(pos.y(), o.y() + p.region.ymin - 0.01) << p.body;
      EXPECT_LE(pos.y(), o.y() + p.region.ymax + 0.01) << p.body;
      EXPECT_LT(pos.z(), q.TableTop() + 0.2) << p.body << " is not resting on the table";
    }
    EXPECT_EQ(sim::FirstWarning(env.data()), "");
  }
}

TEST_P(TaskSweep, ScriptedExpertReachesAGoalThatHolds) {
  sim::Env env(*scene_);
  policies::ScriptedPolicy policy({});
  int successes = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = EpisodeSeed(0, task_->Suite(), task_->Name(), k);
    env.Reset(seed);
    const sim::VariantTask episode_task(*task_, env.variant());  // as RunEpisode does
    policy.Reset(episode_task, seed);
    bool success = false;
    sim::Action last{};
    while (!env.Done() && !success) {
      last = policy.Act(env.Observe()).action;
      env.Step(last);
      success = env.Success();
    }
    if (!success) continue;
    ++successes;
    // LIBERO's goals are states, not moments: they survive the arm standing still for 0.5 s
    // with the gripper as the expert left it (VLABench's select_painting is an event: a
    // press held for 10 steps, which ends when the finger lets go)
    if (task_->Suite() != "libero10") continue;
    const sim::Action hold = {0, 0, 0, 0, 0, 0, last[6]};
    for (int i = 0; i < task_->ControlHz() / 2; ++i) env.Step(hold);
    EXPECT_TRUE(env.Success()) << task_->Name() << " episode " << k << " lost its goal";
  }
  EXPECT_GE(successes, 2) << task_->Name();
}

// the xArm's suites ship 50 starts per task too: seed 0's samples, bit for bit, which Reset(seed,
// k) starts from whatever the seed (the other checks of the sweep are in tests/bullet/)
TEST(XArmSweep, FiftyStoredInitialStatesAreSeedZerosSamples) {
  for (const std::string suite : {"cube", "kitchen"}) {
    for (const auto& t : sim::SuiteTasks(suite)) {
      const auto& task = dynamic_cast<const sim::bullet::XArmTask&>(*t);
      sim::bullet::XArmEnv env(task), env2(task);
      const sim::InitStates* stored = env.init_states();
      ASSERT_NE(stored, nullptr) << "no " << sim::InitStatesFile(task);
      ASSERT_EQ(stored->count(), 50);
      EXPECT_EQ(stored->seed, 0u);
      std::vector<uint64_t> seeds;
      for (int k = 0; k < 50; k += 7) seeds.push_back(EpisodeSeed(0, suite, task.Name(), k));
      const sim::InitStates fresh = sim::SampleTaskInitStates(task, seeds);
      for (size_t i = 0; i < seeds.size(); ++i) EXPECT_EQ(fresh.qpos[i], stored->qpos[7 * i]) << task.Name() << " " << 7 * i;
      env.Reset(12345, 3);
      env2.Reset(EpisodeSeed(0, suite, task.Name(), 3));
      EXPECT_EQ(env.world().StateVector(), env2.world().StateVector()) << task.Name();
      env.Reset(12345, 50);  // past the count: sampled from the seed
      env2.Reset(12345);
      EXPECT_EQ(env.world().StateVector(), env2.world().StateVector()) << task.Name();
      for (int k = 0; k < 50; ++k) {
        env.Reset(0, k);
        EXPECT_FALSE(env.Success()) << task.Name() << " stored state " << k;
        EXPECT_EQ(env.world().Problem(), "") << task.Name() << " stored state " << k;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllSuites, TaskSweep, ::testing::ValuesIn(AllTasks()),
                         [](const ::testing::TestParamInfo<SweepCase>& info) {
                           std::string name = info.param.suite + "_" + std::to_string(info.param.id);
                           for (char& c : name)
                             if (c == '-') c = '_';  // cube-mujoco: gtest names are letters, digits, _
                           return name;
                         });

}  // namespace
}  // namespace fdb::bench
