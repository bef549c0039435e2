// fdbench: a thin main over the bench library (STYLE.md 4).
#include <cstdio>
#include <iostream>

#include "bench/cli.h"
#include "bench/collect.h"
#include "core/dataset.h"
#include "core/error.h"

namespace {

using fdb::bench::Args;
using fdb::bench::OptionSpec;

const std::vector<OptionSpec> kCollectOptions = {
    {"suite", true, "task suite (libero10)"},
    {"task", true, "task ids, comma separated (default: every task)"},
    {"policy", true, "policy (scripted, openvla, pi0, pi05)"},
    {"episodes", true, "episodes per task (default 10)"},
    {"episodes-per-task", true, "same as --episodes"},
    {"seed", true, "collection seed (default 0)"},
    {"out", true, "output dataset folder (resumed when it exists)"},
    {"video", true, "render the first K episodes of each task (default 0)"},
    {"video-size", true, "video frame size in pixels (default 256)"},
    {"jobs", true, "worker threads (default 1)"},
    {"embed-dim", true, "embedding dimension d (default: scripted 64, stand-ins 256)"},
    {"layers", false, "also record per-layer features (openvla: L = 8)"},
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
  c.quiet = args.Has("quiet");
  fdb::bench::CollectSummary s = fdb::bench::Collect(c);
  std::printf("collected %d episodes in %.1f s (%d already complete); dataset %s holds %d, "
              "success %.1f%%, %d videos written\n",
              s.collected, s.seconds, s.episodes - s.collected, c.out.c_str(), s.episodes,
              s.episodes ? 100.0 * s.successes / s.episodes : 0.0, s.videos);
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

void PrintHelp() {
  std::puts(
      "fdbench: failure detection benchmark for VLA policies\n\n"
      "commands:\n"
      "  collect   record rollouts of a policy on a task suite into a dataset folder\n"
      "  info DIR  per-task counts, success rate, lengths and dimensions of a dataset\n\n"
      "run 'fdbench COMMAND --help' for a command's options");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "help") {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (argc >= 3 && std::string(argv[2]) == "--help") {
      if (cmd == "collect") std::cout << fdb::bench::Usage("collect", kCollectOptions);
      else if (cmd == "info") std::cout << "usage: fdbench info DIR\n";
      return 0;
    }
    if (cmd == "collect") return Collect(argc, argv);
    if (cmd == "info") return Info(argc, argv);
    std::fprintf(stderr, "fdbench: unknown command '%s'\n", cmd.c_str());
    PrintHelp();
    return 2;
  } catch (const fdb::Error& e) {
    std::fprintf(stderr, "fdbench %s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  }
}
