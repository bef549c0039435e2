#include "bench/train_policy_cli.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "policies/learned/train.h"

namespace fdb::bench {

const std::vector<OptionSpec> kTrainPolicyOptions = {
    {"arch", true, "openvla (7 autoregressive tokens over 256 bins) or flow (flow-matching action chunks)"},
    {"suite", true, "the demonstrations' suite (checked when given)"},
    {"demos", true, "demonstration folder written by fdbench demos"},
    {"more-demos", true, "more demonstration folders of the suite (hand-off demos), comma separated"},
    {"init", true, "fine-tune this policy file (its weights and normalisation; the network must match)"},
    {"demos-per-task", true, "the first N demonstrations of each task (default: all)"},
    {"task", true, "only these task ids, comma separated (default: every task)"},
    {"epochs", true, "passes over the demonstrations (default 20)"},
    {"batch", true, "minibatch size (default 64)"},
    {"width", true, "trunk width = embedding dimension (default 256)"},
    {"trunk-layers", true, "residual FiLM blocks of the trunk (default 4)"},
    {"horizon", true, "flow: actions per chunk (default 50)"},
    {"execute-steps", true, "flow: actions executed per chunk before replanning (default 5)"},
    {"flow-net", true, "flow: velocity network, mlp (one MLP over the chunk) or tokens (one token per action step; default mlp)"},
    {"lr", true, "peak learning rate of the cosine schedule (default 3e-4)"},
    {"weight-decay", true, "AdamW decoupled weight decay (default 1e-4)"},
    {"warmup", true, "linear warm-up steps (default 100)"},
    {"shift", true, "random-shift padding in pixels, 0 = off (default 4)"},
    {"color-jitter", false, "brightness / contrast jitter"},
    {"seed", true, "initialisation and sampling seed (default 0)"},
    {"jobs", true, "threads of the matrix products (default 1; same bits on any count)"},
    {"checkpoint-seconds", true, "seconds between checkpoints (default 120)"},
    {"out", true, "policy file to write (its checkpoint is OUT.ckpt)"},
    {"quiet", false, "no progress bar"},
};

namespace {
float Float(const Args& args, const std::string& name, float fallback) {
  if (!args.Has(name)) return fallback;
  const std::string s = args.Str(name, "");
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v))
    throw Error("train-policy: --" + name + " expects a number, got '" + s + "'");
  return static_cast<float>(v);
}
}  // namespace

int TrainPolicyCommand(int argc, char** argv) {
  Args args("train-policy", kTrainPolicyOptions, argc, argv, 2);
  if (!args.positional().empty())
    throw Error("train-policy takes no positional argument '" + args.positional()[0] + "'");
  policies::learned::TrainConfig c;
  c.arch = args.Str("arch", c.arch);
  c.suite = args.Str("suite", "");
  c.demos = args.Str("demos", "");
  c.init = args.Str("init", "");
  c.more_demos = args.StrList("more-demos");
  c.demos_per_task = args.Int("demos-per-task", 0);
  c.tasks = args.IntList("task");
  c.epochs = args.Int("epochs", c.epochs);
  c.batch = args.Int("batch", c.batch);
  c.width = args.Int("width", c.width);
  c.trunk_layers = args.Int("trunk-layers", c.trunk_layers);
  c.horizon = args.Int("horizon", c.horizon);
  c.execute_steps = args.Int("execute-steps", c.execute_steps);
  c.flow_net = args.Str("flow-net", c.flow_net);
  c.lr = Float(args, "lr", c.lr);
  c.weight_decay = Float(args, "weight-decay", c.weight_decay);
  c.warmup_steps = args.Int("warmup", c.warmup_steps);
  c.shift_pad = args.Int("shift", c.shift_pad);
  c.color_jitter = args.Has("color-jitter");
  c.seed = args.U64("seed", c.seed);
  c.threads = args.Int("jobs", c.threads);
  c.checkpoint_seconds = Float(args, "checkpoint-seconds", float(c.checkpoint_seconds));
  c.out = args.Str("out", "");
  c.quiet = args.Has("quiet");
  const auto r = policies::learned::TrainPolicy(c);
  std::printf("train-policy: %s policy %s, %d samples per epoch, %lld steps (%s), final epoch loss %.5f, "
              "%.1f s\n",
              c.arch.c_str(), c.out.c_str(), r.samples, static_cast<long long>(r.steps),
              r.resumed_from_step ? ("resumed at step " + std::to_string(r.resumed_from_step)).c_str() : "fresh",
              r.epoch_loss.empty() ? 0.0 : r.epoch_loss.back(), r.seconds);
  return 0;
}

}  // namespace fdb::bench
