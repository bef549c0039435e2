// How well a learned policy reproduces its demonstrations offline: the run-time path
// (Observation -> inputs -> network -> action) on the demonstrations' own observations, its
// action against the recorded one, at every inference step of the first K demonstrations of
// each task. It separates a policy that has not fitted its data (large errors here) from one
// that fits it and still fails in the closed loop (compounding errors, unseen states).
//   build/benchmarks/policies/policy_fit POLICY DEMOS [K]     (K = 2 demonstrations per task)
// Prints, over the 6 pose dimensions and the gripper (actions in [-1, 1]): the executed
// action's mean / median / 90th-percentile |error|; for policies with samples, the error of
// the samples' mean; for chunked policies, the error over the executed part of the chunk.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/episode.h"
#include "core/error.h"
#include "policies/learned/learned_policy.h"
#include "sim/registry.h"
#include "sim/task.h"

namespace fdb {
namespace {

struct Errors {
  std::vector<double> v;
  double Mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
  }
  double Quantile(double q) const {
    std::vector<double> w = v;
    std::sort(w.begin(), w.end());
    return w.empty() ? 0.0 : w[size_t(q * double(w.size() - 1))];
  }
};

int Run(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: policy_fit POLICY DEMOS [K]\n");
    return 2;
  }
  const std::string file = argv[1], demos = argv[2];
  const int K = argc == 4 ? std::atoi(argv[3]) : 2;
  if (K < 1) throw Error("policy_fit: K must be a positive number, not '" + std::string(argv[3]) + "'");
  const core::Dataset ds = core::OpenDataset(demos);
  policies::learned::LearnedPolicyOptions options;
  options.samples = 10;
  auto policy = policies::learned::LearnedPolicy::FromFile("fit", file, options);
  const auto tasks = sim::SuiteTasks(policy->file().suite);
  const int H = policy->Horizon(), A = policy->ActionDim(), N = policy->NumSamples();
  const int exec = policy->file().execute_steps;
  std::map<int, int> taken;
  Errors pose, grip, mean_pose, chunk_pose;
  for (const core::EpisodeMeta& m : ds.metas) {
    if (!m.success || taken[m.task]++ >= K) continue;
    const core::Episode demo = core::LoadEpisode(ds, m);
    policy->Reset(*tasks.at(size_t(m.task)), m.seed);
    for (int t = 0; t < demo.length; ++t) {
      const policies::PolicyOutput out = policy->Act(policies::learned::RecordedObservation(demo, t));
      if (t % exec != 0) continue;  // the chunk's executed steps are scored below
      double e = 0;
      for (int j = 0; j < A - 1; ++j) e += std::abs(out.action[j] - demo.actions(t, j));
      pose.v.push_back(e / (A - 1));
      grip.v.push_back(std::abs(out.action[A - 1] - demo.actions(t, A - 1)));
      if (!out.samples) continue;
      const std::vector<float>& s = *out.samples;  // [N, H, A]
      double em = 0;
      for (int j = 0; j < A - 1; ++j) {
        double mu = 0;
        for (int n = 0; n < N; ++n) mu += s[(size_t(n) * H) * A + j];
        em += std::abs(mu / N - demo.actions(t, j));
      }
      mean_pose.v.push_back(em / (A - 1));
      if (H == 1) continue;
      double ec = 0;
      int count = 0;
      for (int k = 0; k < exec && t + k < demo.length; ++k)
        for (int j = 0; j < A - 1; ++j, ++count) ec += std::abs(s[size_t(k) * A + j] - demo.actions(t + k, j));
      chunk_pose.v.push_back(ec / count);
    }
  }
  if (pose.v.empty()) throw Error("policy_fit: " + demos + " has no successful demonstration");
  std::printf("%s on %s (%d per task): %zu inference steps\n", file.c_str(), demos.c_str(), K, pose.v.size());
  std::printf("  executed action, pose |error|: mean %.4f  median %.4f  p90 %.4f;  gripper mean %.4f  p90 %.4f\n",
              pose.Mean(), pose.Quantile(0.5), pose.Quantile(0.9), grip.Mean(), grip.Quantile(0.9));
  if (!mean_pose.v.empty())
    std::printf("  mean of the %d samples, pose |error|: mean %.4f  median %.4f\n", N, mean_pose.Mean(), mean_pose.Quantile(0.5));
  if (!chunk_pose.v.empty())
    std::printf("  executed %d steps of the chunk, pose |error|: mean %.4f  median %.4f\n", exec, chunk_pose.Mean(), chunk_pose.Quantile(0.5));
  return 0;
}

}  // namespace
}  // namespace fdb

int main(int argc, char** argv) {
  try {
    return fdb::Run(argc, argv);
  } catch (const fdb::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
