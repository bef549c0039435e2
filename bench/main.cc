// fdbench: a thin main over the bench library (STYLE.md 4).
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "bench/cli.h"
#include "bench/closed_loop.h"
#include "bench/cluster.h"
#include "bench/collect.h"
#include "bench/export_hdf5.h"
#include "bench/merge.h"
#include "bench/plan.h"
#include "bench/provenance.h"
#include "bench/demos.h"
#include "bench/train_policy_cli.h"
#include "bench/paper.h"
#include "bench/work_items.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"
#include "detector/hide_and_seek.h"
#include "sim/registry.h"
#include "sim/render.h"
#include "sim/world.h"

namespace {

using fdb::bench::Args;
using fdb::bench::OptionSpec;

const std::vector<OptionSpec> kCollectOptions = {
    {"suite", true, "task suite (libero10, vlabench; cube, kitchen: the xArm on Bullet)"},
    {"task", true, "task ids, comma separated (default: every task)"},
    {"policy", true, "policy (scripted, openvla, pi0, pi05, openvla-bc, pi0-bc, pi05-bc)"},
    {"policy-file", true, "learned policies: a weights file from fdbench train-policy instead of the shipped one"},
    {"images", false, "learned policies: keep the camera images they see in the dataset (about 25 KB a step)"},
    {"episodes", true, "episodes per task (default 10)"},
    {"episodes-per-task", true, "same as --episodes"},
    {"seed", true, "collection seed (default 0)"},
    {"out", true, "output dataset folder (resumed when it exists)"},
    {"video", true, "render the first K episodes of each task (default 0)"},
    {"video-size", true, "video frame size in pixels (default 256)"},
    {"jobs", true, "worker threads (default 1)"},
    {"embed-dim", true, "embedding dimension d (default: scripted 64, stand-ins 256, learned: their width)"},
    {"layers", false, "also record per-layer features (openvla: L = 8)"},
    {"shard", true, "I/N: only the episodes whose id is I modulo N, for fdbench merge (docs/cluster.md)"},
    {"quiet", false, "no progress bar"},
};

int Collect(int argc, char** argv) {
  Args args("collect", kCollectOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("collect takes no positional argument '" + args.positional()[0] + "'");
  fdb::bench::CollectConfig c;
  c.suite = args.Str("suite", c.suite);
  c.tasks = args.IntList("task");
  c.policy = args.Str("policy", c.policy);
  c.episodes_per_task = args.Int("episodes", args.Int("episodes-per-task", c.episodes_per_task));
  c.seed = args.U64("seed", c.seed);
  c.out = args.Str("out", "");
  c.video_per_task = args.Int("video", 0);
  c.video_size = args.Int("video-size", c.video_size);
  c.jobs = args.Int("jobs", c.jobs);
  c.embed_dim = args.Int("embed-dim", c.embed_dim);
  c.layers = args.Has("layers");
  c.policy_file = args.Str("policy-file", "");
  c.images = args.Has("images");
  if (args.Has("shard")) c.shard = fdb::bench::ParseShard(args.Str("shard", ""));
  c.quiet = args.Has("quiet");
  // under mpirun: ranks > 0 collect the shards rank 0 hands out (bench/work_items.h)
  if (fdb::bench::cluster::Rank() > 0) return fdb::bench::ServeWorkItems(c.jobs);
  fdb::bench::CollectSummary s = fdb::bench::CollectOverRanks(c);
  std::printf("collected %d episodes in %.1f s (%d already complete); dataset %s holds %d, "
              "success %.1f%%, %d videos written\n",
              s.collected, s.seconds, s.episodes - s.collected, c.out.c_str(), s.episodes,
              s.episodes ? 100.0 * s.successes / s.episodes : 0.0, s.videos);
  if (s.times.steps > 0) {
    // per environment step, summed over the workers (so with --jobs J the parts add up to
    // about J times the wall time per step)
    const double ms = 1e3 / double(s.times.steps);
    std::printf("per step (%lld steps, ms of worker time): physics %.2f, camera rendering %.2f, "
                "policy %.2f, video %.2f\n",
                static_cast<long long>(s.times.steps), s.times.physics * ms, s.times.cameras * ms,
                s.times.policy * ms, s.times.video * ms);
  }
  return 0;
}

const std::vector<OptionSpec> kDemosOptions = {
    {"suite", true, "task suite (libero10, vlabench; cube, kitchen: the xArm on Bullet)"},
    {"task", true, "task ids, comma separated (default: every task)"},
    {"per-task", true, "successful demonstrations per task (default 25)"},
    {"seed", true, "demonstration seed (default 0)"},
    {"noise", true, "DART sigma on the executed pose actions (default 0.2)"},
    {"image-size", true, "square camera image side in pixels, at most 128 (default 64)"},
    {"image-samples", true, "the images' multisamples per pixel, 0-16 (default: the scene's, MuJoCo's 4)"},
    {"out", true, "output dataset folder (resumed when it exists)"},
    {"jobs", true, "worker threads (default 1)"},
    {"quiet", false, "no progress bar"},
    {"handoff-policy", true, "hand-off demonstrations: this policy drives first, then the expert takes over"},
    {"handoff-policy-file", true, "the hand-off policy's weights (default: the shipped file)"},
    {"handoff-steps", true, "LO,HI: the hand-off policy's steps before the expert, uniform per attempt"},
};

int Demos(int argc, char** argv) {
  Args args("demos", kDemosOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("demos takes no positional argument '" + args.positional()[0] + "'");
  fdb::bench::DemosConfig c;
  c.suite = args.Str("suite", c.suite);
  c.tasks = args.IntList("task");
  c.per_task = args.Int("per-task", c.per_task);
  c.seed = args.U64("seed", c.seed);
  c.noise = args.Double("noise", c.noise);
  c.image_size = args.Int("image-size", c.image_size);
  c.image_samples = args.Int("image-samples", c.image_samples);
  c.out = args.Str("out", "");
  c.jobs = args.Int("jobs", c.jobs);
  c.quiet = args.Has("quiet");
  c.handoff_policy = args.Str("handoff-policy", "");
  c.handoff_policy_file = args.Str("handoff-policy-file", "");
  if (args.Has("handoff-steps")) {
    const std::vector<int> steps = args.IntList("handoff-steps");
    if (steps.size() != 2) throw fdb::Error("demos: --handoff-steps takes LO,HI (two step counts)");
    c.handoff_min = steps[0];
    c.handoff_max = steps[1];
  } else if (!c.handoff_policy.empty()) {
    throw fdb::Error("demos: --handoff-policy needs --handoff-steps LO,HI");
  }
  const fdb::bench::DemosSummary s = fdb::bench::Demos(c);
  std::printf("demos: wrote %d demonstrations in %.1f s (%d attempts, %d succeeded; %.2f episodes/s); "
              "dataset %s holds %d\n",
              s.collected, s.seconds, s.attempts, s.successes,
              s.seconds > 0 ? s.attempts / s.seconds : 0.0, c.out.c_str(), s.demos);
  if (!c.handoff_policy.empty()) {
    std::printf("demos: %d attempts completed by %s before the hand-off (not demonstrations)\n", s.policy_done,
                c.handoff_policy.c_str());
    for (const std::string& t : s.short_tasks) std::printf("demos: left short, attempts ran out: %s\n", t.c_str());
  }
  return 0;
}

const std::vector<OptionSpec> kMergeOptions = {
    {"out", true, "merged dataset folder (created, or an earlier merge to add shards to)"},
    {"quiet", false, "no progress bar"},
};

int Merge(int argc, char** argv) {
  Args args("merge", kMergeOptions, argc, argv, 2);
  fdb::bench::MergeConfig c;
  c.inputs = args.positional();
  c.out = args.Str("out", "");
  c.quiet = args.Has("quiet");
  const fdb::bench::MergeSummary s = fdb::bench::Merge(c);
  const fdb::bench::Completeness& k = s.completeness;
  std::printf("merge: added %d episodes (%d byte-identical duplicates); %s holds %d of %zu expected%s\n",
              s.added, s.duplicates, c.out.c_str(), s.episodes, k.expected.size(),
              k.missing.empty() ? "" : " (fdbench info lists the missing ones)");
  return 0;
}

const std::vector<OptionSpec> kExportOptions = {
    {"format", true, "libero-hdf5: the HDF5 layout LIBERO and robomimic load (default)"},
    {"task", true, "only these task ids, comma separated (default: every task)"},
    {"successes-only", false, "only the successful episodes"},
};

int Export(int argc, char** argv) {
  Args args("export", kExportOptions, argc, argv, 2);
  if (args.positional().size() != 2) throw fdb::Error("usage: fdbench export [--format libero-hdf5] DATASET OUT.hdf5");
  fdb::bench::ExportConfig c;
  c.format = args.Str("format", c.format);
  c.dataset = args.positional()[0];
  c.out = args.positional()[1];
  c.tasks = args.IntList("task");
  c.successes_only = args.Has("successes-only");
  const fdb::bench::ExportSummary s = fdb::bench::ExportDataset(c);
  std::printf("export: %d episodes (%lld steps) written to %s\n", s.demos, s.samples, c.out.c_str());
  return 0;
}

const std::vector<OptionSpec> kPlanOptions = {
    {"run", true, "a paper or eval run folder (its cache holds every fit's recorded seconds)"},
    {"nodes", true, "node counts to predict, comma separated (default 1,2,8,32,128)"},
};

int Plan(int argc, char** argv) {
  Args args("plan", kPlanOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("plan takes no positional argument '" + args.positional()[0] + "'");
  const std::string run = args.Str("run", "");
  if (run.empty()) throw fdb::Error("plan: --run RUN_DIR is required");
  std::vector<int> nodes = args.IntList("nodes");
  if (nodes.empty()) nodes = {1, 2, 8, 32, 128};
  const auto items = fdb::bench::ReadPlanItems(run);
  if (items.empty()) throw fdb::Error("plan: " + run + "/cache holds no method fit");
  const fdb::bench::Plan p = fdb::bench::MakePlan(items, nodes);
  int loops = 0;
  for (const auto& it : items) loops += it.method == "closed-loop";
  const std::string what = p.longest.method == "closed-loop"
                               ? p.longest.dataset
                               : p.longest.method + ", " + p.longest.dataset + ", split seed " + std::to_string(p.longest.split_seed);
  std::printf("plan: %d work items (%d method fits with scoring, %d closed-loop items), %.1f s in all; the longest: %s (%s) %.1f s\n",
              p.items, p.items - loops, loops, p.total, p.longest.label.c_str(), what.c_str(), p.longest.seconds);
  std::printf("%8s %16s %16s %10s\n", "nodes", "makespan (s)", "lower bound (s)", "speed-up");
  for (const auto& r : p.rows)
    std::printf("%8d %16.1f %16.1f %10.2f\n", r.nodes, r.makespan, r.lower_bound, p.total / r.makespan);
  return 0;
}

int Info(int argc, char** argv) {
  Args args("info", {}, argc, argv, 2);
  if (args.positional().size() != 1) throw fdb::Error("usage: fdbench info DIR");
  fdb::core::Dataset ds = fdb::core::OpenDataset(args.positional()[0]);
  // validate every episode's arrays too, so that info doubles as a checker
  for (const auto& m : ds.metas) fdb::core::LoadEpisode(ds, m);
  fdb::bench::PrintInfo(ds, std::cout);
  return 0;
}

const std::vector<OptionSpec> kInitStatesOptions = {
    {"suite", true, "suites, comma separated (default: every suite)"},
    {"count", true, "states per task (default 50)"},
    {"seed", true, "collection seed the states are sampled from (default 0)"},
    {"out", true, "folder that receives init_states/<suite>/<task>.json (default: the assets folder)"},
};


const std::vector<OptionSpec> kPaperOptions = {
    {"preset", true, "tiny (CI), quick (the README's main job) or full (paper scale); default quick"},
    {"out", true, "run folder: datasets, caches, score exports (default runs/PRESET)"},
    {"results", true, "where tables/, figures/, videos/ and index.html go (default: results for full, OUT/results otherwise)"},
    {"jobs", true, "worker threads (default 1)"},
    {"seed", true, "collection seed (default 0)"},
    {"policies", true, "learned (openvla-bc, pi0-bc, pi05-bc; default) or standins (openvla, pi0, pi05)"},
    {"checkpoint-seconds", true, "seconds between a Hide-and-Seek fit's training checkpoints (default 300)"},
    {"quiet", false, "no progress bars"},
};

const std::vector<OptionSpec> kEvalOptions = {
    {"data", true, "dataset folder (fdbench collect, or scripts/convert_safe.py output)"},
    {"eval-data", true, "evaluate on this dataset's rollouts of the same tasks instead (fitted and calibrated on --data: the engine shift)"},
    {"preset", true, "tiny, quick or full: split seeds and epochs (default quick)"},
    {"epochs", true, "Hide-and-Seek epochs (default: the preset's)"},
    {"seen", true, "seen task count (default 7 of 10)"},
    {"unseen", true, "unseen task count (default 3 of 10)"},
    {"methods", true, "comma-separated methods (default: hide-and-seek and every baseline; none: only the --scores methods)"},
    {"scores", true, "an outside method's scores, added to every table: a CSV episode_id,window,score or an fdbench score export seed<k>/<method>.json (repeatable; docs/protocol.md)"},
    {"hns-preset", true, "Hide-and-Seek preset (default, openvla-libero, pi0-libero, pi05-vlabench, real-robot; default: from the dataset's policy)"},
    {"out", true, "run folder for caches and score exports (default runs/eval)"},
    {"results", true, "where the tables go (default OUT/results)"},
    {"jobs", true, "worker threads (default 1)"},
    {"checkpoint-seconds", true, "seconds between a Hide-and-Seek fit's training checkpoints (default 300)"},
    {"quiet", false, "no progress bars"},
};

double CheckpointSeconds(const Args& args) {
  const double s = args.Double("checkpoint-seconds", 300);
  if (!(s > 0)) throw fdb::Error("--checkpoint-seconds must be > 0");
  return s;
}

int Paper(int argc, char** argv) {
  Args args("paper", kPaperOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("paper takes no positional argument '" + args.positional()[0] + "'");
  fdb::bench::PaperConfig c;
  c.preset = fdb::bench::GetPreset(args.Str("preset", "quick"));
  c.run_dir = args.Str("out", "runs/" + c.preset.name);
  // only the full preset writes the committed results/ by default
  c.results_dir = args.Str("results", c.preset.name == "full" ? "results" : c.run_dir + "/results");
  c.jobs = args.Int("jobs", 1);
  c.seed = args.U64("seed", 0);
  c.policies = args.Str("policies", c.policies);
  fdb::bench::PaperPolicies(c.policies);  // checks the name before any work
  c.checkpoint_seconds = CheckpointSeconds(args);
  c.quiet = args.Has("quiet");
  if (fdb::bench::cluster::Rank() > 0) return fdb::bench::ServeWorkItems(c.jobs);  // under mpirun
  const auto s = fdb::bench::RunPaper(c);
  std::printf("paper (preset %s): %d tables, %d figures, %d errors in %.1f s; report %s/index.html\n",
              c.preset.name.c_str(), s.tables, s.figures, s.errors, s.seconds, c.results_dir.c_str());
  return s.errors ? 3 : 0;
}

int Eval(int argc, char** argv) {
  Args args("eval", kEvalOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("eval takes no positional argument '" + args.positional()[0] + "'");
  fdb::bench::EvalConfig c;
  c.data = args.Str("data", "");
  c.eval_data = args.Str("eval-data", "");
  c.preset = fdb::bench::GetPreset(args.Str("preset", "quick"));
  if (args.Has("epochs")) {
    c.preset.epochs = args.Int("epochs", c.preset.epochs);
    if (c.preset.epochs < 1) throw fdb::Error("eval: --epochs must be >= 1");
    c.preset.warmup = std::min(c.preset.warmup, c.preset.epochs);
  }
  if (args.Has("seen") != args.Has("unseen")) throw fdb::Error("eval: give both --seen and --unseen, or neither");
  if (args.Has("seen")) {
    fdb::bench::ProtocolConfig pc;
    pc.seen_tasks = args.Int("seen", 7);
    pc.unseen_tasks = args.Int("unseen", 3);
    c.protocol = pc;
  }
  c.methods = args.StrList("methods");
  c.scores = args.All("scores");
  c.hns_preset = args.Str("hns-preset", "");
  if (!c.hns_preset.empty()) fdb::detector::HnsPreset(c.hns_preset);  // unknown names fail before any work
  c.run_dir = args.Str("out", "runs/eval");
  c.results_dir = args.Str("results", c.run_dir + "/results");
  c.jobs = args.Int("jobs", 1);
  c.checkpoint_seconds = CheckpointSeconds(args);
  c.quiet = args.Has("quiet");
  if (fdb::bench::cluster::Rank() > 0) return fdb::bench::ServeWorkItems(c.jobs);  // under mpirun
  const auto s = fdb::bench::RunEval(c);
  std::printf("eval: %d tables in %s/tables, %d errors, %.1f s\n", s.tables, c.results_dir.c_str(), s.errors, s.seconds);
  return s.errors ? 3 : 0;
}

int InitStates(int argc, char** argv) {
  Args args("init-states", kInitStatesOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("init-states takes no positional argument '" + args.positional()[0] + "'");
  std::vector<std::string> suites = args.StrList("suite");
  if (suites.empty()) suites = fdb::sim::Suites();
  const auto files = fdb::bench::WriteInitStates(suites, args.Int("count", 50), args.U64("seed", 0),
                                                 args.Str("out", fdb::sim::AssetsDir()));
  std::printf("wrote %zu initial-state files\n", files.size());
  return 0;
}

const std::vector<OptionSpec> kClosedLoopOptions = {
    {"suite", true, "task suite (libero10, vlabench)"},
    {"task", true, "task ids, comma separated (default: every task)"},
    {"policy", true, "the monitored policy (scripted, openvla, pi0, pi05, openvla-bc, pi0-bc, pi05-bc)"},
    {"policy-file", true, "learned policies: a weights file instead of the shipped one"},
    {"episodes-per-task", true, "episodes per task (default 10): collect's episodes, same seeds and starts"},
    {"episodes", true, "same as --episodes-per-task"},
    {"seed", true, "collection seed (default 0)"},
    {"detector", true, "a Hide-and-Seek detector file (saved with its band, or calibrated on --train-data)"},
    {"train-data", true, "a dataset of the same suite and policy: fit (without --detector) and calibrate on it"},
    {"alpha", true, "the band's significance level with --train-data (default 0.2)"},
    {"epochs", true, "Hide-and-Seek epochs when fitting on --train-data (default: its preset's)"},
    {"seen", true, "--train-data's seen task count (default 7 of 10), with --unseen"},
    {"unseen", true, "--train-data's unseen task count (default 3 of 10), with --seen"},
    {"on-alarm", true, "stop, takeover (the scripted expert from the true state) or replan"},
    {"takeover-steps", true, "the operator's step budget (default 300)"},
    {"sweep-methods", true, "baselines on the assistance curve beside Hide-and-Seek, comma separated (e.g. mahalanobis,safe-mlp)"},
    {"sweep-configs", true, "a JSON file {method: config} with the sweep baselines' configs (default: each one's defaults)"},
    {"sweep", false, "also the assistance curve: the same episodes at alpha 0.01 .. 0.5, with no monitor and an oracle at the onset (needs --train-data; with replan each alpha replays its replans)"},
    {"max-replans", true, "replans per episode at most (default 3)"},
    {"video", true, "render the first K episodes of each task: the monitored branch with the score and band (default 0)"},
    {"video-size", true, "video frame size in pixels (default 256)"},
    {"jobs", true, "worker threads (default 1)"},
    {"out", true, "output folder: closed_loop.json, tables/, detector.hns"},
    {"quiet", false, "no progress bar"},
};

int ClosedLoop(int argc, char** argv) {
  Args args("closed-loop", kClosedLoopOptions, argc, argv, 2);
  if (!args.positional().empty()) throw fdb::Error("closed-loop takes no positional argument '" + args.positional()[0] + "'");
  fdb::bench::ClosedLoopConfig c;
  c.suite = args.Str("suite", c.suite);
  c.tasks = args.IntList("task");
  c.policy = args.Str("policy", c.policy);
  c.policy_file = args.Str("policy-file", "");
  c.episodes_per_task = args.Int("episodes-per-task", args.Int("episodes", c.episodes_per_task));
  c.seed = args.U64("seed", c.seed);
  c.detector = args.Str("detector", "");
  c.train_data = args.Str("train-data", "");
  if (args.Has("alpha")) c.alpha = args.Double("alpha", 0.2);
  c.train_epochs = args.Int("epochs", 0);
  if (args.Has("seen") != args.Has("unseen")) throw fdb::Error("closed-loop: give both --seen and --unseen, or neither");
  c.seen_tasks = args.Int("seen", 0);
  c.unseen_tasks = args.Int("unseen", 0);
  if (args.Has("seen") && (c.seen_tasks < 1 || c.unseen_tasks < 1))
    throw fdb::Error("closed-loop: --seen and --unseen must be >= 1");
  if (!args.Has("on-alarm")) throw fdb::Error("closed-loop: --on-alarm stop|takeover|replan is required");
  c.on_alarm = fdb::bench::ParseOnAlarm(args.Str("on-alarm", ""));
  c.takeover_steps = args.Int("takeover-steps", c.takeover_steps);
  c.max_replans = args.Int("max-replans", c.max_replans);
  if (args.Has("sweep")) c.sweep_alphas = fdb::bench::AssistanceAlphas();
  c.sweep_methods = args.StrList("sweep-methods");
  if (args.Has("sweep-configs")) {
    const std::string file = args.Str("sweep-configs", "");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(fdb::core::ReadFile(file));
    } catch (const nlohmann::json::exception& e) {
      throw fdb::Error(file + ": not JSON (" + e.what() + ")");
    }
    if (!j.is_object()) throw fdb::Error(file + ": must be a JSON object {method: config object}");
    for (const auto& [name, config] : j.items()) {
      if (!config.is_object()) throw fdb::Error(file + ": the config of " + name + " is not a JSON object");
      c.sweep_configs[name] = config;
    }
  }
  c.video_per_task = args.Int("video", 0);
  c.video_size = args.Int("video-size", c.video_size);
  c.jobs = args.Int("jobs", c.jobs);
  c.out = args.Str("out", "");
  c.quiet = args.Has("quiet");
  if (fdb::bench::cluster::Rank() > 0) return fdb::bench::ServeWorkItems(c.jobs);  // under mpirun
  fdb::bench::RunClosedLoopOverRanks(c);  // under mpirun: the episodes over the ranks
  const auto r = fdb::bench::RunClosedLoop(c);
  const auto& s = r.summary;
  std::printf("closed-loop: %d episodes, %s on alarm (alpha %.2f): success %.1f%% without the monitor, %.1f%% with it; "
              "%d alarms (%d necessary, %d unnecessary), %.1f us per monitor step; %.1f s -> %s\n",
              s.episodes, fdb::bench::OnAlarmName(c.on_alarm), r.alpha, 100 * s.success_no_monitor,
              100 * s.success_with_monitor, s.alarms, s.necessary, s.unnecessary, s.monitor_us_per_step, s.seconds,
              c.out.c_str());
  if (!r.figure.empty()) std::printf("closed-loop: assistance curve %s\n", r.figure.c_str());
  return 0;
}

void PrintHelp() {
  std::puts(
      "fdbench: failure detection benchmark for VLA policies\n\n"
      "commands:\n"
      "  collect   record rollouts of a policy on a task suite into a dataset folder\n"
      "  demos     the scripted expert's demonstrations with camera images (behaviour cloning)\n"
      "  train-policy  behaviour-clone a VLA-like policy (openvla tokens or flow chunks) on demos\n"
      "  merge DIR... --out DIR  merge the shards of a collection (collect --shard I/N) into one\n"
      "  plan --run RUN_DIR  predicted makespan of a run's method fits on K nodes\n"
      "  export DATASET OUT.hdf5  a dataset in LIBERO's / robomimic's HDF5 layout\n"
      "  info DIR  per-task counts, success rate, lengths and dimensions of a dataset\n"
      "  paper     the paper's protocol end to end: rollouts, every method, tables, figures,\n"
      "            report (cached: a rerun resumes and regenerates the outputs)\n"
      "  eval      the protocol on one dataset (--data DIR), e.g. converted real rollouts\n"
      "  closed-loop  the Monitor inside the rollout: an intervention on its first alarm and a\n"
      "            counterfactual fork per episode (stop, takeover, replan)\n"
      "  init-states  regenerate the stored initial states of every task (assets/init_states/)\n\n"
      "run 'fdbench COMMAND --help' for a command's options");
}

}  // namespace

int main(int argc, char** argv) {
  // before any thread starts: setenv is not safe beside other threads' getenv
  fdb::sim::PrepareSoftwareRenderer();
  // under mpirun / srun: MPI for the whole run, finalised (and the other ranks stopped) on exit
  fdb::bench::cluster::Session mpi(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    const std::string lib = fdb::bench::cluster::MpiLibrary();
    std::printf("fdbench %s\nMPI: %s\n", fdb::bench::BuildVersion().c_str(),
                lib.empty() ? "not built (install libopenmpi-dev and rebuild for mpirun -n R fdbench paper|eval|collect)"
                            : (lib + " (mpirun -n R fdbench paper|eval|collect)").c_str());
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "help") {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (argc >= 3 && std::string(argv[2]) == "--help") {
      if (cmd == "collect") std::cout << fdb::bench::Usage("collect", kCollectOptions);
      else if (cmd == "demos") std::cout << fdb::bench::Usage("demos", kDemosOptions);
      else if (cmd == "train-policy") std::cout << fdb::bench::Usage("train-policy", fdb::bench::kTrainPolicyOptions);
      else if (cmd == "info") std::cout << "usage: fdbench info DIR\n";
      else if (cmd == "plan") std::cout << fdb::bench::Usage("plan", kPlanOptions);
      else if (cmd == "export") std::cout << "usage: fdbench export [--format libero-hdf5] DATASET OUT.hdf5\n" << fdb::bench::Usage("export", kExportOptions);
      else if (cmd == "merge") std::cout << "usage: fdbench merge DIR... --out DIR\n" << fdb::bench::Usage("merge", kMergeOptions);
      else if (cmd == "paper") std::cout << fdb::bench::Usage("paper", kPaperOptions);
      else if (cmd == "eval") std::cout << fdb::bench::Usage("eval", kEvalOptions);
      else if (cmd == "closed-loop") std::cout << fdb::bench::Usage("closed-loop", kClosedLoopOptions);
      else if (cmd == "init-states") std::cout << fdb::bench::Usage("init-states", kInitStatesOptions);
      return 0;
    }
    const bool distributed = cmd == "collect" || cmd == "paper" || cmd == "eval" || cmd == "closed-loop";
    if (fdb::bench::cluster::Rank() > 0 && !distributed) return 0;  // under mpirun: rank 0 alone runs the rest
    if (cmd == "collect") return Collect(argc, argv);
    if (cmd == "demos") return Demos(argc, argv);
    if (cmd == "train-policy") return fdb::bench::TrainPolicyCommand(argc, argv);
    if (cmd == "info") return Info(argc, argv);
    if (cmd == "merge") return Merge(argc, argv);
    if (cmd == "export") return Export(argc, argv);
    if (cmd == "plan") return Plan(argc, argv);
    if (cmd == "paper") return Paper(argc, argv);
    if (cmd == "eval") return Eval(argc, argv);
    if (cmd == "closed-loop") return ClosedLoop(argc, argv);
    if (cmd == "init-states") return InitStates(argc, argv);
    std::fprintf(stderr, "fdbench: unknown command '%s'\n", cmd.c_str());
    PrintHelp();
    return 2;
  } catch (const fdb::Error& e) {
    std::fprintf(stderr, "fdbench %s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  }
}
