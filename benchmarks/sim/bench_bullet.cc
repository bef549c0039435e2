// The xArm 6 on Bullet (issue 17): physics steps per second of the arm, its gripper and four
// resting 5 cm cubes at 500 Hz (50 solver iterations), under a moving delta action, and one
// 20 Hz control step (25 physics steps, the Cartesian controller included).
//
// BM_ExpertEpisodes/S/T: the scripted expert on task T of suite S (0 CUBE, 1 KITCHEN), 50
// starts (seeds 0-49) per iteration: episodes per second and the share solved (the goal held
// for 0.5 s).
//
// BM_CubeScene/E: the engine shift's physics cost: the CUBE scene of task 0 (arm, gripper,
// four cubes, the container) on engine E (0 Bullet's xArm, 1 MuJoCo's Panda: suites cube and
// cube-mujoco) through the engine seam, 20 Hz control steps of a moving delta action, each 25
// physics steps at 500 Hz with the engine's controller; items per second = physics steps per
// second (resets, every 300 control steps, not timed).
//
// BM_Collect160/S: `fdbench collect` of the paper's 160 rollouts of a suite (40 per task; 0
// CUBE, 1 KITCHEN, 2 CUBE on MuJoCo) by the openvla competence stand-in on 2 jobs, no video:
// the collection's wall time.
//
//   build/benchmarks/sim/bench_bullet
#include <benchmark/benchmark.h>

#include <cmath>

#include <filesystem>
#include <unistd.h>

#include "bench/collect.h"
#include "policies/scripted.h"
#include "sim/bullet/xarm.h"
#include "sim/bullet/xarm_env.h"
#include "sim/registry.h"

namespace {

using fdb::sim::bullet::XArmWorld;

void AddCubes(XArmWorld& w) {
  const double xs[] = {0.35, 0.45, 0.35, 0.45}, ys[] = {-0.1, -0.1, 0.1, 0.1};
  for (int i = 0; i < 4; ++i) w.AddBody({.name = "cube" + std::to_string(i), .pos = {xs[i], ys[i], 0.025}});
}

void BM_XArmPhysicsStep(benchmark::State& state) {
  XArmWorld w;
  AddCubes(w);
  int64_t steps = 0;
  for (auto _ : state) {
    if (steps % w.substeps() == 0) {
      const double s = 0.01 * double(steps / w.substeps());
      w.SetAction({0.5 * std::sin(s), 0.5 * std::cos(s), 0.2 * std::sin(2 * s), 0, 0, 0.1, std::sin(s)});
    }
    w.PhysicsStep();
    ++steps;
  }
  state.SetItemsProcessed(steps);  // items per second = physics steps per second
}
BENCHMARK(BM_XArmPhysicsStep);

void BM_XArmControlStep(benchmark::State& state) {
  XArmWorld w;
  AddCubes(w);
  int64_t k = 0;
  for (auto _ : state) {
    const double s = 0.01 * double(k++);
    w.Step({0.5 * std::sin(s), 0.5 * std::cos(s), 0.2 * std::sin(2 * s), 0, 0, 0.1, std::sin(s)});
  }
  state.SetItemsProcessed(k);
}
BENCHMARK(BM_XArmControlStep)->Unit(benchmark::kMillisecond);

void BM_ExpertEpisodes(benchmark::State& state) {
  const auto tasks = state.range(0) == 0 ? fdb::sim::bullet::CubeTasks() : fdb::sim::bullet::KitchenTasks();
  const auto& task = *tasks.at(size_t(state.range(1)));
  fdb::sim::bullet::XArmEnv env(task);
  fdb::policies::ScriptedPolicy expert(fdb::policies::PolicyConfig{});
  int episodes = 0, solved = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    for (uint64_t seed = 0; seed < 50; ++seed) {
      env.Reset(seed);
      expert.Reset(task, seed);
      int held = 0;
      while (!env.Done() && held < 10) {
        env.Step(expert.Act(env.Observe()).action);
        held = env.Success() ? held + 1 : 0;
      }
      steps += env.step();
      ++episodes;
      solved += held >= 10;
    }
  }
  state.counters["solved"] = double(solved) / double(episodes);
  state.counters["control_steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(episodes);
  state.SetLabel(task.Name());
}
BENCHMARK(BM_ExpertEpisodes)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->Unit(benchmark::kSecond)->Iterations(1);

void BM_CubeScene(benchmark::State& state) {
  const auto tasks = fdb::sim::SuiteTasks(state.range(0) == 0 ? "cube" : "cube-mujoco");
  const auto& task = *tasks.front();
  const auto scene = fdb::sim::MakeScene(task);
  const auto env = fdb::sim::MakeEnvironment(task, scene.get());
  env->Reset(0, 0);
  int64_t k = 0;
  for (auto _ : state) {
    if (env->step() >= 300) {
      state.PauseTiming();
      env->Reset(0, 0);
      state.ResumeTiming();
    }
    const double s = 0.05 * double(k++);
    env->Step({0.5 * std::sin(s), 0.5 * std::cos(s), 0.2 * std::sin(2 * s), 0, 0, 0.1, std::sin(s)});
  }
  const int substeps = 500 / task.ControlHz();
  state.SetItemsProcessed(k * substeps);  // physics steps (the time per iteration: one control step)
  state.SetLabel(task.Engine());
}
BENCHMARK(BM_CubeScene)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

void BM_Collect160(benchmark::State& state) {
  namespace fs = std::filesystem;
  const std::string out = (fs::temp_directory_path() / ("fdb_bench_collect160_" + std::to_string(::getpid()))).string();
  fdb::bench::CollectConfig c;
  c.suite = state.range(0) == 0 ? "cube" : state.range(0) == 1 ? "kitchen" : "cube-mujoco";
  c.policy = "openvla";
  c.episodes_per_task = 40;
  c.jobs = 2;
  c.quiet = true;
  c.out = out;
  fdb::bench::CollectSummary s;
  for (auto _ : state) {
    fs::remove_all(out);
    s = fdb::bench::Collect(c);
  }
  fs::remove_all(out);
  state.counters["episodes"] = s.episodes;
  state.counters["success"] = double(s.successes) / std::max(1, s.episodes);
  state.counters["steps"] = double(s.times.steps);
  state.SetLabel(c.suite);
}
BENCHMARK(BM_Collect160)->DenseRange(0, 2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
