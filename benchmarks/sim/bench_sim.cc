// Simulation speed (issue 2): the raw mj_step rate of the LIBERO-10 task 0 scene, the rate of
// the whole collection loop (policy, control and recording, no video), and the off-screen
// renderer's frames per second.
//
// Raw physics replays, with nothing but mj_step, the exact ctrl sequence that one scripted
// episode applied, from the same initial state, so both numbers cover the same trajectory
// and contacts. Overhead of the loop = CollectLoop time / RawPhysics time - 1.
//
// Wall time on a shared 2-core machine is noisy, so BM_LoopOverhead runs the two back to
// back in every iteration and compares their thread CPU times (CLOCK_THREAD_CPUTIME_ID),
// which other processes do not inflate. (callgrind cannot run this binary: OpenCV pulls in
// libhwy, whose RDTSCP valgrind 3.19 does not decode.)
#include <benchmark/benchmark.h>

#include <time.h>

#include <cstdlib>
#include <memory>

#include "bench/collect.h"
#include "bench/rollout.h"
#include "policies/scripted.h"
#include "sim/registry.h"
#include "sim/render.h"

namespace {

using namespace fdb;

struct Fixture {
  std::unique_ptr<sim::Task> task;
  std::unique_ptr<sim::Scene> scene;
  uint64_t seed = bench::EpisodeSeed(0, "libero10", "put_soup_and_sauce_in_basket", 0);
  std::vector<double> ctrl;   // every substep's ctrl of one scripted episode
  sim::DataPtr initial;       // the state the episode's first control step starts from
  int steps = 0;

  Fixture() {
    setenv("FDB_ASSETS", FDB_SOURCE_ASSETS_DIR, 0);
    task = std::move(sim::SuiteTasks("libero10")[0]);
    scene = std::make_unique<sim::Scene>(*task);
    sim::Env env(*scene);
    policies::ScriptedPolicy policy({});
    env.Reset(seed);
    initial = sim::MakeData(scene->model());
    mj_copyData(initial.get(), scene->model(), env.data());
    bench::RolloutOptions options;
    options.ctrl_log = &ctrl;
    steps = bench::RunEpisode(env, policy, 0, seed, options).length;
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_RawPhysicsEpisode(benchmark::State& state) {
  Fixture& f = Get();
  const mjModel* m = f.scene->model();
  sim::DataPtr d = sim::MakeData(m);
  const int substeps = static_cast<int>(f.ctrl.size()) / m->nu;
  for (auto _ : state) {
    mj_copyData(d.get(), m, f.initial.get());
    for (int i = 0; i < substeps; ++i) {
      mju_copy(d->ctrl, f.ctrl.data() + static_cast<size_t>(i) * m->nu, m->nu);
      mj_step(m, d.get());
    }
    benchmark::DoNotOptimize(d->qpos[0]);
  }
  state.counters["control_steps"] = f.steps;
  // items = mj_step calls: items_per_second is the raw stepping rate
  state.SetItemsProcessed(state.iterations() * substeps);
}
BENCHMARK(BM_RawPhysicsEpisode)->Unit(benchmark::kMillisecond);

void BM_CollectLoopEpisode(benchmark::State& state) {
  Fixture& f = Get();
  sim::Env env(*f.scene);
  policies::ScriptedPolicy policy({});
  int steps = 0;
  for (auto _ : state) {
    core::Episode e = bench::RunEpisode(env, policy, 0, f.seed);
    steps = e.length;
    benchmark::DoNotOptimize(e.embeddings.data());
  }
  state.counters["control_steps"] = steps;
  state.SetItemsProcessed(state.iterations() * steps);
}
BENCHMARK(BM_CollectLoopEpisode)->Unit(benchmark::kMillisecond);

double ThreadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void BM_LoopOverhead(benchmark::State& state) {
  Fixture& f = Get();
  const mjModel* m = f.scene->model();
  sim::DataPtr d = sim::MakeData(m);
  const int substeps = static_cast<int>(f.ctrl.size()) / m->nu;
  sim::Env env(*f.scene);
  policies::ScriptedPolicy policy({});
  double raw = 0, loop = 0;
  for (auto _ : state) {
    double t0 = ThreadSeconds();
    mj_copyData(d.get(), m, f.initial.get());
    for (int i = 0; i < substeps; ++i) {
      mju_copy(d->ctrl, f.ctrl.data() + static_cast<size_t>(i) * m->nu, m->nu);
      mj_step(m, d.get());
    }
    double t1 = ThreadSeconds();
    core::Episode e = bench::RunEpisode(env, policy, 0, f.seed);
    double t2 = ThreadSeconds();
    benchmark::DoNotOptimize(e.embeddings.data());
    raw += t1 - t0;
    loop += t2 - t1;
  }
  state.counters["raw_ms"] = 1e3 * raw / state.iterations();
  state.counters["loop_ms"] = 1e3 * loop / state.iterations();
  state.counters["mj_step_us"] = 1e6 * raw / state.iterations() / substeps;
  state.counters["overhead_pct"] = 100.0 * (loop / raw - 1.0);
}
BENCHMARK(BM_LoopOverhead)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_RenderAgentview(benchmark::State& state) {
  Fixture& f = Get();
  const int size = static_cast<int>(state.range(0));
  sim::Env env(*f.scene);
  env.Reset(f.seed);
  auto renderer = sim::MakeOsMesaRenderer(f.scene->model(), size, size);
  sim::Image img;
  for (auto _ : state) {
    renderer->Render(env.model(), env.data(), "agentview", &img);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}
// wall-clock time: Mesa's software rasteriser runs on the calling thread (sim/render.h sets
// LP_NUM_THREADS=0), or on its own pool when the environment names a count
BENCHMARK(BM_RenderAgentview)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

// The observation images of a policy that asks for them (bench::RunEpisode): both cameras of
// sim::ObservationCameras() at the policy's ImageSize() and ImageSamples() (the second
// argument: -1 = the scene's 4x multisampling, 0 = none), once per control step: Time is one
// step's pair (wall clock). The default demonstration image size (bench/demos.h) was chosen from
// these figures. The cost hardly depends on the size; multisampling is most of it (llvmpipe's
// per-sample coverage loop is the hottest code of the profile): AMD EPYC Zen 5, 6.91 ms a pair
// at 64 px against 2.47 ms without, so a policy trained on `fdbench demos --image-samples 0`
// renders about 2.8x cheaper.
void BM_RenderObservationCameras(benchmark::State& state) {
  Fixture& f = Get();
  const int size = static_cast<int>(state.range(0));
  sim::Env env(*f.scene);
  env.Reset(f.seed);
  auto renderer = sim::MakeOsMesaRenderer(f.scene->model(), size, size, static_cast<int>(state.range(1)));
  sim::Image img;
  for (auto _ : state) {
    for (const std::string& camera : sim::ObservationCameras()) {
      renderer->Render(env.model(), env.data(), camera, &img);
      benchmark::DoNotOptimize(img.rgb.data());
    }
  }
  state.counters["bytes_per_step"] = 2.0 * size * size * 3;
}
BENCHMARK(BM_RenderObservationCameras)
    ->ArgsProduct({{32, 64, 96, 128}, {sim::kSceneSamples, 0}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
