// `fdbench demos` as a library function (STYLE.md 4): the scripted expert's demonstrations
// with camera images, proprioception and clean actions, for behaviour cloning.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/image.h"

namespace fdb::bench {

// Measured choices. Image size (benchmarks/sim/bench_sim.cc, BM_RenderObservationCameras):
// OSMesa's cost per step for both cameras is nearly all fixed overhead: 14.2, 18.2, 14.0 and
// 14.4 ms wall (mean of 3, +-2 ms) at 32, 64, 96 and 128 px on the shared 2-core dev machine,
// so size does not decide it; 64 px is what the small conv encoder of behaviour cloning
// takes, at a quarter of 128's storage (24.6 KB a step). DART sigma: on LIBERO-10 tasks 0, 4 and 8 (8 sampled starts each) the expert
// succeeds in 24/24 at 0.1, 23/24 at 0.2 and 20/24 at 0.3, so 0.2 is the largest that keeps
// its success rate high (VLABench task 2: 4/8, 6/8, 8/8, noisy whatever sigma).
inline constexpr int kDefaultDemoImageSize = 64;
inline constexpr double kDefaultDemoNoise = 0.2;

struct DemosConfig {
  std::string suite = "libero10";
  std::vector<int> tasks;        // task ids; empty = every task of the suite
  int per_task = 25;             // successful demonstrations per task (the paper fine-tunes on 25)
  uint64_t seed = 0;
  double noise = kDefaultDemoNoise;         // DART sigma on the executed pose actions
  int image_size = kDefaultDemoImageSize;   // square side of both cameras' images
  // their multisamples per pixel (sim::MakeOsMesaRenderer; -1 = the scene's, MuJoCo's 4). A
  // policy trained on them records it and is rendered with it; 0 makes the cameras about 2.8x
  // cheaper under llvmpipe. Recorded in the manifest only when not -1 (older folders keep
  // their recipe).
  int image_samples = sim::kSceneSamples;
  int jobs = 1;
  std::string out;
  bool quiet = false;
  // Hand-off demonstrations (DAgger-style recovery data, `--handoff-policy`): a policy (a
  // learned one, typically a first round of the policy being trained) drives each attempt from
  // its sampled start for k steps, without noise, k drawn uniformly from [handoff_min,
  // handoff_max]; then the scripted expert takes over with the subgoals the failure tracker
  // has not seen achieved (sim/remaining_plan.h) and DART noise, and the demonstration is the
  // expert's part alone: its observations start where the policy's mistakes led. An attempt
  // the policy completes by itself before k, or the expert does not finish, gives none.
  std::string handoff_policy;       // empty: the expert drives from the start
  std::string handoff_policy_file;  // its weights (empty: the shipped file)
  int handoff_min = 0, handoff_max = 0;
};

struct DemosSummary {
  int demos = 0;       // in the dataset after the run
  int collected = 0;   // written by this run
  int attempts = 0;    // episodes run by this run
  int successes = 0;   // of those attempts
  int policy_done = 0;  // hand-off: attempts the policy completed before its hand-off step
  // hand-off: "task name: made of wanted" for tasks whose attempts ran out first
  std::vector<std::string> short_tasks;
  double seconds = 0;
};

// Attempt a = 0, 1, ... of a task gets the seed DemoSeed(seed, suite, task, a) (hand-off:
// HandoffDemoSeed) and starts from the state Env::Reset(that seed, -1) samples (never a stored
// evaluation start); the scripted expert drives it with DART noise from the stream (seed,
// "dart/<suite>/<task>", a) on the executed pose actions while the clean actions are
// recorded (hand-off: the policy first, for k steps from the stream (seed,
// "handoff/<suite>/<task>", a); the noise stream's first draw goes to the expert's first
// step). Demo i of a task (id task * per_task + i) is its i-th successful attempt in attempt
// order, so the dataset is the same whatever `jobs` is. Resumable: complete demos are
// skipped. Throws fdb::Error on a bad config, on a rerun with other settings, and naming the
// task when fewer than per_task of its first 4 * per_task attempts succeed (hand-off: 8 *
// per_task attempts, after which the task is left short and named in the summary, since
// some of a policy's mistakes cannot be recovered from).
DemosSummary Demos(const DemosConfig& config);

// The seed of attempt a of a task, as Demos assigns it.
uint64_t DemoSeed(uint64_t seed, const std::string& suite, const std::string& task, int attempt);
uint64_t HandoffDemoSeed(uint64_t seed, const std::string& suite, const std::string& task, int attempt);

}  // namespace fdb::bench
