// The learned policies' speed: one inference step (two camera images through the encoder, the
// trunk, the head and N = 10 samples) on one thread, and one behaviour-cloning training step
// (forward + backward + AdamW on a batch of 64), for both architectures at the default sizes
// (64 x 64 images, width 256), the flow head with either velocity network (mlp, tokens).
// Target (issue 15): an inference step within 10 ms on one core.
//   build/benchmarks/policies/bench_policies --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "core/random.h"
#include "nn/adamw.h"
#include "nn/threads.h"
#include "policies/learned/learned_policy.h"
#include "sim/registry.h"

namespace fdb::policies::learned {
namespace {

// arch: openvla, flow (the MLP velocity network) or flow-tokens
PolicyFile DefaultPolicy(const std::string& arch, int width) {
  PolicyFile f;
  f.model.arch = arch == "flow-tokens" ? "flow" : arch;
  f.model.flow_net = arch == "flow-tokens" ? "tokens" : "mlp";
  f.model.width = width;
  f.vocab = {"<unk>", "bowl", "in", "put", "the"};
  f.model.vocab = static_cast<int>(f.vocab.size());
  std::vector<float> actions;
  core::Rng rng(1, "bench");
  for (int i = 0; i < 700; ++i) actions.push_back(float(rng.Uniform(-1, 1)));
  f.actions = nn::ActionNormalizer::Fit(actions.data(), 100, 7, {false, false, false, false, false, false, true});
  f.proprio_mean.assign(f.model.proprio_dim, 0.f);
  f.proprio_std.assign(f.model.proprio_dim, 1.f);
  f.execute_steps = f.model.arch == "flow" ? 5 : 1;
  VlaNet net(f.model);
  f.params.resize(size_t(net.param_count()));
  net.Init(f.params.data(), 0);
  return f;
}

sim::Observation FakeObservation(int size, const std::string* instruction) {
  sim::Observation obs;
  obs.instruction = instruction;
  core::Rng rng(2, "bench-image");
  for (int c = 0; c < 2; ++c) {
    sim::Image im;
    im.width = im.height = size;
    im.rgb.resize(size_t(size) * size * 3);
    for (auto& v : im.rgb) v = uint8_t(rng.UniformInt(0, 255));
    obs.images.push_back(std::move(im));
  }
  return obs;
}

// one inference step: Reset before each Act so that the flow policy plans every time
void BM_InferenceStep(benchmark::State& state, const std::string& arch) {
  nn::SetThreads(1);
  const int width = static_cast<int>(state.range(0));
  LearnedPolicy policy("bench", DefaultPolicy(arch, width), {10, false});
  const auto tasks = sim::SuiteTasks("libero10");
  const std::string instruction = "put the bowl in the basket";
  const sim::Observation obs = FakeObservation(policy.ImageSize(), &instruction);
  uint64_t seed = 0;
  for (auto _ : state) {
    policy.Reset(*tasks.front(), seed++);
    benchmark::DoNotOptimize(policy.Act(obs));
  }
}
BENCHMARK_CAPTURE(BM_InferenceStep, openvla, std::string("openvla"))->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InferenceStep, flow, std::string("flow"))->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InferenceStep, flow_tokens, std::string("flow-tokens"))->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

// one training step on a batch of 64 (the trainer's inner loop without data loading)
void BM_TrainStep(benchmark::State& state, const std::string& arch) {
  const int threads = static_cast<int>(state.range(0));
  nn::SetThreads(threads);
  PolicyFile f = DefaultPolicy(arch, 256);
  const VlaNet net(f.model);
  const int B = 64, S = f.model.image_size, A = f.model.action_dim;
  core::Rng rng(3, "bench-batch");
  Inputs in;
  for (int c = 0; c < 2; ++c) {
    in.images.emplace_back(3 * S * S, B);
    for (int64_t i = 0; i < in.images.back().size(); ++i) in.images.back().data()[i] = float(rng.Uniform(-1, 1));
  }
  in.proprio = nn::Mat::Random(f.model.proprio_dim, B);
  in.words.assign(B, {3, 4, 1, 2, 4});
  std::vector<int32_t> targets(size_t(B) * A);
  for (auto& t : targets) t = rng.UniformInt(0, 255);
  nn::Mat chunks = nn::Mat::Random(f.model.horizon * A, B), dh;
  VlaNet::Cache cache;
  nn::CategoricalHead::Cache tc;
  nn::FlowHead::Cache fc;
  nn::FloatVector grad(f.params.size());
  nn::AdamW opt(net.param_count(), {});
  for (auto _ : state) {
    std::fill(grad.begin(), grad.end(), 0.f);
    const nn::Mat& h = net.Trunk(f.params.data(), in, cache);
    if (arch == "openvla") {
      net.token_head()->Loss(f.params.data(), h, targets, tc, grad.data(), &dh);
    } else {
      net.flow_head()->Loss(f.params.data(), h, chunks, rng, fc, grad.data(), &dh);
    }
    net.TrunkBackward(f.params.data(), in, dh, cache, grad.data());
    opt.Step(f.params.data(), grad.data());
  }
  state.counters["samples_per_s"] = benchmark::Counter(double(B) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["trunk_GFLOPs"] =
      benchmark::Counter(3 * 2 * net.TrunkMacsPerSample() * B * state.iterations() * 1e-9, benchmark::Counter::kIsRate);
  nn::SetThreads(1);
}
BENCHMARK_CAPTURE(BM_TrainStep, openvla, std::string("openvla"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TrainStep, flow, std::string("flow"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TrainStep, flow_tokens, std::string("flow-tokens"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace fdb::policies::learned

BENCHMARK_MAIN();
