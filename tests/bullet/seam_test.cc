// The engine seam on the xArm (issue 17): MuJoCo's renderer drawing the Bullet world through its
// twin, and the failure tracker (written once, over FailureView) reading Bullet's state.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "policies/scripted.h"
#include "sim/bullet/xarm_env.h"
#include "sim/failure.h"
#include "sim/registry.h"
#include "sim/render.h"

namespace fdb::sim::bullet {
namespace {

int DifferingPixels(const Image& a, const Image& b) {
  int n = 0;
  for (size_t i = 0; i + 2 < a.rgb.size(); i += 3)
    n += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  return n;
}

TEST(XArmRender, TheCamerasShowTheArmAndTheCubesWhereTheyProject) {
  const auto tasks = CubeTasks();
  XArmEnv env(*tasks[0]);
  env.Reset(3);
  const int size = 128;
  auto renderer = MakeOsMesaRenderer(env.RenderModel(), size, size);
  Image agent, wrist, empty;
  renderer->Render(env.RenderModel(), env.RenderData(), "agentview", &agent);
  renderer->Render(env.RenderModel(), env.RenderData(), "eye_in_hand", &wrist);
  ASSERT_EQ(agent.width, size);
  ASSERT_EQ(wrist.rgb.size(), agent.rgb.size());
  // each cube's centre projects onto a pixel of its colour (the agentview sees all four)
  const struct {
    const char* body;
    int channel;  // the dominant one
  } cubes[] = {{"red_cube", 0}, {"green_cube", 1}, {"blue_cube", 2}};
  for (const auto& c : cubes) {
    const Eigen::Vector3d p = env.world().BodyPose(env.world().FindBody(c.body)).pos;
    double col, row;
    ASSERT_TRUE(ProjectToPixel(env.RenderModel(), env.RenderData(), "agentview", p.data(), size, size, &col, &row));
    ASSERT_TRUE(col >= 0 && col < size && row >= 0 && row < size) << c.body;
    const uint8_t* px = agent.pixel(int(col), int(row));
    for (int k = 0; k < 3; ++k) {
      if (k == c.channel) continue;
      EXPECT_GT(px[c.channel], px[k] + 40) << c.body << " at " << col << "," << row;
    }
  }
  // an empty twin (no shapes) draws a different picture, and so does the wrist camera
  ModelPtr bare = LoadModelFromString(TwinMjcf({}));
  DataPtr bare_data = MakeData(bare.get());
  mj_forward(bare.get(), bare_data.get());
  auto bare_renderer = MakeOsMesaRenderer(bare.get(), size, size);
  bare_renderer->Render(bare.get(), bare_data.get(), "agentview", &empty);
  EXPECT_GT(DifferingPixels(agent, empty), size * size / 10);
  EXPECT_GT(DifferingPixels(agent, wrist), size * size / 10);
  // the twin follows the world: after the arm moves, the frame changes
  for (int i = 0; i < 10; ++i) env.Step({0, 0, 1, 0, 0, 0, -1});
  Image moved;
  renderer->Render(env.RenderModel(), env.RenderData(), "agentview", &moved);
  EXPECT_GT(DifferingPixels(agent, moved), 50);
}

// drives the scripted expert of `plan_task` on env's episode; after the first `until` returns
// true, holds still with the gripper open for the rest of the steps. The tracker watches env's
// own task's plan.
FailureTracker Watch(XArmEnv& env, const Task& plan_task, uint64_t seed,
                     const std::function<bool(const XArmEnv&)>& until, int steps) {
  env.Reset(seed);
  FailureTracker tracker(env.failure_view(), env.task().Plan());
  tracker.Start(env.failure_view());
  policies::ScriptedPolicy expert({});
  expert.Reset(plan_task, seed);
  bool released = false;
  for (int t = 0; t < steps; ++t) {
    released = released || until(env);
    env.Step(released ? Action{0, 0, 0, 0, 0, 0, -1} : expert.Act(env.Observe()).action);
    tracker.Update(env.failure_view(), t);
  }
  return tracker;
}

TEST(XArmFailures, ACubeLetGoInMidAirIsADrop) {
  const auto tasks = CubeTasks();
  XArmEnv env(*tasks[0]);
  env.Reset(1);
  const double z0 = env.world().BodyPose(env.world().FindBody("yellow_cube")).pos.z();
  const FailureTracker t = Watch(
      env, *tasks[0], 1,
      [&](const XArmEnv& e) { return e.world().BodyPose(e.world().FindBody("yellow_cube")).pos.z() > z0 + 0.08; },
      120);
  ASSERT_TRUE(t.First().has_value());
  EXPECT_EQ(t.First()->type, core::FailureType::kDrop);
  EXPECT_EQ(t.First()->detail, "yellow_cube");
  EXPECT_GT(t.First()->step, 5);
}

TEST(XArmFailures, PickingTheGreenCubeForTheYellowTaskIsTheWrongObjectAndASolvedEpisodeHasNoOnset) {
  const auto tasks = CubeTasks();
  XArmEnv env(*tasks[0]);
  const FailureTracker wrong = Watch(env, *tasks[1], 2, [](const XArmEnv&) { return false; }, 120);
  ASSERT_TRUE(wrong.First().has_value());
  EXPECT_EQ(wrong.First()->type, core::FailureType::kWrongObject);
  EXPECT_EQ(wrong.First()->detail, "green_cube");
  const FailureTracker right = Watch(env, *tasks[0], 2, [](const XArmEnv&) { return false; }, 120);
  EXPECT_TRUE(env.Success());
  EXPECT_FALSE(right.First().has_value()) << right.First()->detail;
  EXPECT_FALSE(right.Onset(true, 120).has_value());
  EXPECT_EQ(right.AchievedPrefix(env.task().Plan()), 1);
}

TEST(XArmSeam, TheRegistryGivesTheCubeAndKitchenSuitesOnBullet) {
  for (const std::string suite : {"cube", "kitchen"}) {
    const auto tasks = SuiteTasks(suite);
    ASSERT_EQ(tasks.size(), 4u);
    for (const auto& t : tasks) {
      EXPECT_EQ(t->Suite(), suite);
      EXPECT_EQ(t->Engine(), "bullet");
      EXPECT_EQ(MakeScene(*t), nullptr);
      auto env = MakeEnvironment(*t, nullptr);
      EXPECT_EQ(env->Engine(), "bullet");
      env->Reset(0);
      EXPECT_FALSE(env->Success());
      EXPECT_EQ(env->instruction(), t->Instruction());
    }
  }
}

}  // namespace
}  // namespace fdb::sim::bullet
