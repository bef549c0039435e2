#include "tests/fuzz/targets.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "bench/cli.h"
#include "bench/experiment.h"
#include "bench/protocol.h"
#include "bench/score_files.h"
#include "bench/table.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/npy.h"
#include "detector/hide_and_seek.h"
#include "detector/synthetic.h"
#include "policies/learned/policy_file.h"
#include "sim/init_states.h"
#include "sim/registry.h"
#include "sim/scene.h"

namespace fdb::fuzz {

namespace fs = std::filesystem;

namespace {

// A scratch folder of this process (tmpfs when there is one), made once.
const fs::path& Scratch() {
  static const fs::path dir = [] {
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("fdb_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void WriteBytes(const fs::path& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

void Npy(const uint8_t* data, size_t size) { core::DecodeNpy(Text(data, size), "fuzz.npy"); }

// A dataset folder whose manifest is the input; episode folders 0-3 hold valid arrays
// (T = 6, d = 4, A = 7), so a manifest that names them reaches the array checks.
void Manifest(const uint8_t* data, size_t size) {
  static const fs::path dir = [] {
    const fs::path d = Scratch() / "dataset";
    for (int id = 0; id < 4; ++id) {
      const fs::path e = d / core::EpisodeDirName(id);
      fs::create_directories(e);
      std::vector<float> emb(6 * 4, 0.5f), act(6 * 7, 0.1f);
      core::WriteNpyF32((e / "embeddings.npy").string(), {6, 4}, emb.data());
      core::WriteNpyF32((e / "actions.npy").string(), {6, 7}, act.data());
    }
    return d;
  }();
  WriteBytes(dir / "dataset.json", data, size);
  const core::Dataset ds = core::OpenDataset(dir.string());
  for (const core::EpisodeMeta& m : ds.metas) core::LoadEpisode(ds, m);
}

void InitStates(const uint8_t* data, size_t size) {
  static const std::vector<std::unique_ptr<sim::Task>> tasks = sim::SuiteTasks("libero10");  // the scene keeps its task
  static const std::unique_ptr<sim::Scene> scene = std::make_unique<sim::Scene>(*tasks[0]);
  sim::InitStatesFromJson(Text(data, size), *scene, "fuzz.json");
}

void Detector(const uint8_t* data, size_t size) {
  const fs::path path = Scratch() / "detector.hns";
  WriteBytes(path, data, size);
  detector::HideAndSeek::Loaded l = detector::HideAndSeek::Load(path.string());
  if (l.band) l.band->upper(0);
}

// A training checkpoint: a tiny fit resumes from the input when it is a valid checkpoint of the
// same fit, and must ignore (or refuse with fdb::Error) anything else.
void HnsCheckpoint(const uint8_t* data, size_t size) {
  static const TinyFit fit = CheckpointFit();
  std::vector<const core::Episode*> train;
  for (const auto& e : fit.episodes) train.push_back(&e);
  detector::HideAndSeek h(fit.config);
  detector::FitOptions fo = fit.options;
  fo.checkpoint = (Scratch() / "fit.ckpt").string();
  WriteBytes(fo.checkpoint, data, size);
  h.Fit(train, fo);
}

void PolicyFileTarget(const uint8_t* data, size_t size) {
  const fs::path path = Scratch() / "policy.fdbpolicy";
  WriteBytes(path, data, size);
  policies::learned::LoadPolicy(path.string());
}

// Ten tasks of three short episodes and the protocol's split seed 0: what a score file is
// checked against.
struct ScoreWorld {
  std::vector<core::Episode> eps;
  std::vector<const core::Episode*> ptr;
  std::vector<bench::Split> splits;
};
const ScoreWorld& World() {
  static const ScoreWorld w = [] {
    ScoreWorld w;
    for (int i = 0; i < 30; ++i) {
      core::Episode e;
      e.id = i;
      e.task = i % 10;
      e.length = 5 + i % 4;
      e.success = i % 3 != 0;
      w.eps.push_back(e);
    }
    for (const auto& e : w.eps) w.ptr.push_back(&e);
    w.splits = {bench::MakeSplit(w.ptr, {}, 0)};
    return w;
  }();
  return w;
}

void ScoreCsv(const uint8_t* data, size_t size) {
  const fs::path path = Scratch() / "scores.csv";
  WriteBytes(path, data, size);
  bench::LoadOutsideScores(path.string(), World().ptr, World().splits, 2);
}

// An fdbench score export: the input is the JSON; its curves file, if it names "m.npy", is a
// valid [30, 4] array.
void ScoreExport(const uint8_t* data, size_t size) {
  static const fs::path dir = [] {
    const fs::path d = Scratch() / "scores" / "seed0";
    fs::create_directories(d);
    std::vector<float> curves(30 * 4, 0.25f);
    core::WriteNpyF32((d / "m.npy").string(), {30, 4}, curves.data());
    return d;
  }();
  WriteBytes(dir / "m.json", data, size);
  bench::LoadOutsideScores((dir / "m.json").string(), World().ptr, World().splits, 2);
}

void TableJson(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(Text(data, size), nullptr, false);
  if (j.is_discarded()) return;  // not JSON: the reader's caller reports the parse error
  bench::TableFromJson(j);
}

// The command-line parser: NUL- or newline-separated arguments, then every typed accessor.
void Cli(const uint8_t* data, size_t size) {
  static const std::vector<bench::OptionSpec> specs = {
      {"suite", true, ""}, {"task", true, ""}, {"episodes", true, ""}, {"seed", true, ""},
      {"alpha", true, ""}, {"quiet", false, ""}, {"scores", true, ""}};
  std::vector<std::string> args = {"fdbench", "cmd"};
  std::string cur;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    const char ch = char(data[i]);
    if (ch == '\0' || ch == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) args.push_back(cur);
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  const bench::Args a("cmd", specs, int(argv.size()), argv.data(), 2);
  a.Str("suite", "");
  a.IntList("task");
  a.Int("episodes", 1);
  a.U64("seed", 0);
  a.Double("alpha", 0.2);
  a.Has("quiet");
  a.All("scores");
}

}  // namespace

TinyFit CheckpointFit() {
  TinyFit f;
  detector::SyntheticOptions so;
  so.episodes = 4;
  so.dim = 3;
  so.min_steps = 6, so.max_steps = 8;
  f.episodes = detector::MakeSyntheticEpisodes(so);
  f.config.hidden = 4;
  f.config.epochs = 2;
  f.config.warmup_epochs = 1;
  f.config.batch_size = 2;
  f.options.window = 2;
  return f;
}

void WriteScoreExportSeed(const std::string& dir) {
  bench::ScoreSet set;
  set.label = set.method = "m";
  set.window = 2;
  for (const core::Episode* e : World().ptr) set.curves.push_back(std::vector<float>(size_t((e->length + 1) / 2), 0.25f));
  bench::ExportScores(set, World().ptr, World().splits.front(), dir, "m");
}

const std::vector<Target>& Targets() {
  static const std::vector<Target> t = {
      {"npy", Npy},
      {"manifest", Manifest},
      {"init-states", InitStates},
      {"detector", Detector},
      {"hns-checkpoint", HnsCheckpoint},
      {"policy-file", PolicyFileTarget},
      {"score-csv", ScoreCsv},
      {"score-export", ScoreExport},
      {"table-json", TableJson},
      {"cli", Cli},
  };
  return t;
}

const Target& FindTarget(const std::string& name) {
  for (const Target& t : Targets())
    if (t.name == name) return t;
  throw Error("fuzz: unknown target '" + name + "'");
}

bool RunOne(const Target& target, const uint8_t* data, size_t size) {
  try {
    target.run(data, size);
    return true;
  } catch (const Error&) {
    return false;  // the documented answer to bad bytes
  }
}

}  // namespace fdb::fuzz
