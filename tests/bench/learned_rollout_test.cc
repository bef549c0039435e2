// The learning stack end to end in the simulator: the scripted expert's demonstrations with
// images (fdbench demos), a tiny behaviour-cloned policy trained on three of them until its
// loss is near zero, and that policy, seeing only images, proprioception and the instruction,
// rolled out from the demonstrations' start states, where it must succeed (on at least two of
// the three).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "bench/demos.h"
#include "bench/rollout.h"
#include "core/dataset.h"
#include "policies/learned/learned_policy.h"
#include "policies/learned/policy_file.h"
#include "policies/learned/train.h"
#include "sim/env.h"
#include "sim/registry.h"
#include "sim/scene.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;

// VLABench's shortest primitive task (the expert needs about 30 steps at 10 Hz)
constexpr char kSuite[] = "vlabench";
constexpr int kTask = 0;

// per_task 32-pixel demonstrations of kTask into dir/demos
DemosConfig TaskDemos(int per_task, const std::string& dir) {
  DemosConfig dc;
  dc.suite = kSuite;
  dc.tasks = {kTask};
  dc.per_task = per_task;
  dc.image_size = 32;
  dc.out = dir + "/demos";
  dc.quiet = true;
  return dc;
}

TEST(LearnedRollout, TinyPolicyOverfitsThreeDemonstrationsAndSucceedsFromTheirStarts) {
  const std::string dir = testing::TempDir() + "/learned_rollout";
  fs::remove_all(dir);
  DemosConfig dc = TaskDemos(3, dir);
  // noise-free demonstrations: a policy that reproduces them replays them; DART's recoveries
  // are for generalisation, which three demonstrations cannot teach
  dc.noise = 0;
  dc.jobs = 2;
  Demos(dc);

  for (const std::string arch : {"openvla", "flow"}) {
    policies::learned::TrainConfig tc;
    tc.arch = arch;
    tc.demos = dc.out;
    tc.epochs = arch == "openvla" ? 150 : 300;
    tc.batch = 16;
    // the flow head's velocity network needs more width per predicted chunk than the token head
    tc.width = arch == "openvla" ? 64 : 128;
    tc.trunk_layers = 2;
    tc.horizon = 4;
    tc.execute_steps = arch == "openvla" ? 1 : 4;  // flow: the whole chunk, as pi0 executes
    tc.lr = 2e-3f;
    tc.weight_decay = 0.f;
    tc.warmup_steps = 20;
    tc.shift_pad = 0;
    tc.threads = 1;  // one thread: ctest runs tests side by side, and OpenMP spin-waits collapse then
    tc.out = dir + "/" + arch + ".policy";
    tc.quiet = true;
    const policies::learned::TrainResult r = policies::learned::TrainPolicy(tc);
    ASSERT_TRUE(r.finished);
    // near zero: cross-entropy over 256 bins starts near ln 256 = 5.5, the flow-matching loss
    // near 1 + E[a^2] = 1.5 (its floor for a deterministic target is 0, approached slowly)
    std::printf("%s: training loss %.4f -> %.4f over %d epochs of %d samples\n", arch.c_str(),
                r.epoch_loss.front(), r.epoch_loss.back(), tc.epochs, r.samples);
    EXPECT_LT(r.epoch_loss.back(), arch == "openvla" ? 0.1 : 0.15) << arch;

    const core::Dataset ds = core::OpenDataset(dc.out);
    ASSERT_EQ(ds.metas.size(), 3u);
    const auto tasks = sim::SuiteTasks(kSuite);
    const sim::Scene scene(*tasks[kTask]);
    sim::Env env(scene);
    policies::learned::LearnedPolicyOptions o;
    o.samples = 0;
    auto policy = policies::learned::LearnedPolicy::FromFile("tiny-" + arch, tc.out, o, arch);
    // the run-time path (Observation -> inputs -> head -> action) reproduces the training
    // labels on the demonstrations' own observations
    std::vector<double> errors;
    for (const core::EpisodeMeta& m : ds.metas) {
      const core::Episode demo = core::LoadEpisode(ds, m);
      policy->Reset(*tasks[kTask], m.seed);
      for (int t = 0; t < demo.length; ++t) {
        const policies::PolicyOutput out = policy->Act(policies::learned::RecordedObservation(demo, t));
        if (arch == "flow" && t % tc.execute_steps != 0) continue;
        for (int j = 0; j < 7; ++j) errors.push_back(std::abs(out.action[j] - demo.actions(t, j)));
      }
    }
    std::sort(errors.begin(), errors.end());
    const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
    std::printf("%s: |action - demonstration action| on the demonstrations' observations: median %.4f, "
                "90th percentile %.4f\n", arch.c_str(), median, p90);
    EXPECT_LT(p90, 0.1) << arch;
    int successes = 0;
    for (const core::EpisodeMeta& m : ds.metas) {
      // the demonstration's own start: Env::Reset(seed, -1) samples it again
      const core::Episode e = RunEpisode(env, *policy, m.id, m.seed, {}, -1);
      std::printf("%s: demo %d (length %d) -> %s in %d steps\n", arch.c_str(), m.id, m.length,
                  e.success ? "success" : "failure", e.length);
      successes += e.success;
    }
    // the closed loop amplifies the last bits, which differ with the build's vector width
    // (Eigen's packet reductions): on Zen 3 (AVX2) both architectures replayed 3 of 3, on Zen 5
    // (AVX-512) openvla 2 of 3, its quantised actions (1/256 bins) drifting off one start
    EXPECT_GE(successes, 2) << arch;
  }
}

// SIGKILL at a random moment of a real `fdbench train-policy` (checkpoints at every step), then
// a rerun: the weights equal an uninterrupted run's, bit for bit.
TEST(LearnedTrainKill, KilledRunResumesToTheSameWeights) {
  const std::string dir = testing::TempDir() + "/learned_kill";
  fs::remove_all(dir);
  const DemosConfig dc = TaskDemos(1, dir);
  Demos(dc);
  const std::string train = std::string(FDBENCH_BINARY) + " train-policy --arch flow --demos " + dc.out +
                            " --epochs 60 --batch 8 --width 32 --trunk-layers 2 --horizon 4 --quiet";
  ASSERT_EQ(std::system((train + " --out " + dir + "/whole.policy >/dev/null 2>&1").c_str()), 0);
  const std::string killed = dir + "/killed.policy";
  // killed after 1.5 s (a checkpoint after every step), rerun to the end
  const std::string cmd = train + " --checkpoint-seconds 0 --out " + killed +
                          " >/dev/null 2>&1 & pid=$!; sleep 1.5; kill -9 $pid; wait $pid; true";
  ASSERT_EQ(std::system(("bash -c '" + cmd + "'").c_str()), 0);
  const bool interrupted = fs::exists(killed + ".ckpt") && !fs::exists(killed);
  ASSERT_EQ(std::system((train + " --out " + killed + " >/dev/null 2>&1").c_str()), 0);
  const auto a = policies::learned::LoadPolicy(dir + "/whole.policy");
  const auto b = policies::learned::LoadPolicy(killed);
  EXPECT_TRUE(a.params == b.params);
  EXPECT_EQ(a.training.at("epoch_loss"), b.training.at("epoch_loss"));
  EXPECT_FALSE(fs::exists(killed + ".ckpt"));
  std::printf("killed mid-run with a checkpoint on disk: %s\n", interrupted ? "yes" : "no (finished first)");
}

}  // namespace
}  // namespace fdb::bench
