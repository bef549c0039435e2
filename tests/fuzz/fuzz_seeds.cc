// Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/): small valid files
// of every format the project writes, named ok_*, plus a few near misses. Regenerate with
//   build/tests/fuzz/fuzz_seeds tests/fuzz/corpus
// (the replay test checks that every ok_* seed is accepted by its reader).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/table.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"
#include "core/npy.h"
#include "detector/conformal.h"
#include "detector/hide_and_seek.h"
#include "detector/synthetic.h"
#include "policies/learned/model.h"
#include "policies/learned/policy_file.h"
#include "sim/init_states.h"
#include "sim/registry.h"
#include "sim/scene.h"
#include "tests/fuzz/targets.h"

namespace fs = std::filesystem;
using namespace fdb;

namespace {

void Put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  core::WriteFileAtomic((dir / name).string(), bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  const fs::path tmp = fs::temp_directory_path() / "fdb_fuzz_seeds";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    // npy: the three dtypes, and a truncated one
    const std::vector<float> f = {1.5f, -2.f, 0.f, 3.25f, 7.f, 8.f};
    const std::vector<int32_t> i = {0, 5, 9};
    const std::vector<uint8_t> u = {1, 2, 3, 4};
    Put(root / "npy", "ok_f32.npy", core::EncodeNpy(core::NpyDtype::kFloat32, {2, 3}, f.data()));
    Put(root / "npy", "ok_i32.npy", core::EncodeNpy(core::NpyDtype::kInt32, {3}, i.data()));
    Put(root / "npy", "ok_u8.npy", core::EncodeNpy(core::NpyDtype::kUInt8, {1, 2, 2}, u.data()));
    const std::string whole = core::EncodeNpy(core::NpyDtype::kFloat32, {2, 3}, f.data());
    Put(root / "npy", "truncated.npy", whole.substr(0, whole.size() - 5));

    // manifest: the fixture folders of the target hold episodes 0-3 with T = 6, d = 4, A = 7
    nlohmann::json m = {{"schema_version", 1}, {"suite", "libero10"}, {"policy", "scripted"}, {"embed_dim", 4},
                        {"action_dim", 7}, {"control_hz", 20},
                        {"tasks", {{{"id", 0}, {"name", "a"}, {"instruction", "do a"}}, {{"id", 1}, {"name", "b"}, {"instruction", "do b"}}}},
                        {"provenance", nlohmann::json::object()}, {"episodes", nlohmann::json::array()}};
    for (int id = 0; id < 4; ++id) {
      core::EpisodeMeta e;
      e.id = id;
      e.task = id % 2;
      e.seed = 100 + id;
      e.success = id % 2 == 0;
      e.length = 6;
      if (!e.success) e.onset_step = 3, e.failure_type = core::FailureType::kDrop;
      e.dir = core::EpisodeDirName(id);
      m["episodes"].push_back(core::MetaToJson(e));
    }
    Put(root / "manifest", "ok_dataset.json", m.dump(1));
    m["episodes"][1]["onset_step"] = 9;
    Put(root / "manifest", "onset_past_end.json", m.dump(1));

    // init-states: the stored states of LIBERO-10 task 0 (what the target's scene loads)
    {
      auto tasks = sim::SuiteTasks("libero10");
      const sim::Scene scene(*tasks[0]);
      Put(root / "init-states", "ok_task0.json",
          core::ReadFile((fs::path(sim::AssetsDir()) / sim::InitStatesFile(*tasks[0])).string()));
      const sim::InitStates s = sim::SampleInitStates(scene, {1, 2});
      Put(root / "init-states", "ok_two.json", sim::InitStatesToJson(s, *tasks[0]));
    }

    // detector and its training checkpoint: the checkpoint target's own fit
    {
      const fdb::fuzz::TinyFit fit = fdb::fuzz::CheckpointFit();
      std::vector<const core::Episode*> train;
      for (const auto& e : fit.episodes) train.push_back(&e);
      detector::HideAndSeek h(fit.config);
      h.Fit(train, fit.options);
      h.Save((tmp / "d.hns").string(), detector::FixedBand(0.5f));
      Put(root / "detector", "ok_banded.hns", core::ReadFile((tmp / "d.hns").string()));
      h.Save((tmp / "n.hns").string());
      Put(root / "detector", "ok_plain.hns", core::ReadFile((tmp / "n.hns").string()));
      // stopped after one epoch: a checkpoint the target's fit resumes from
      detector::HideAndSeek g(fit.config);
      detector::FitOptions fo = fit.options;
      fo.checkpoint = (tmp / "fit.ckpt").string();
      fo.stop_after_epochs = 1;
      try {
        g.Fit(train, fo);
      } catch (const Error&) {
      }
      Put(root / "hns-checkpoint", "ok_epoch1.ckpt", core::ReadFile(fo.checkpoint));
    }

    // policy-file: a tiny flow policy with random weights
    {
      policies::learned::PolicyFile p;
      p.model.arch = "flow";
      p.model.image_size = 16;
      p.model.channels = {2};
      p.model.kernels = {3};
      p.model.strides = {2};
      p.model.width = 8;
      p.model.trunk_layers = 1;
      p.model.word_dim = 2;
      p.model.vocab = 2;
      p.model.horizon = 2;
      p.model.flow_layers = 2;
      p.model.euler_steps = 1;
      const std::vector<float> acts = {0, 0.1f, -0.1f, 0.2f, 0, 0, -1, 0.3f, 0, 0.1f, 0, 0.2f, 0.1f, 1};
      p.actions = nn::ActionNormalizer::Fit(acts.data(), 2, 7, {false, false, false, false, false, false, true});
      p.proprio_mean.assign(10, 0.f);
      p.proprio_std.assign(10, 1.f);
      p.vocab = {"<unk>", "do"};
      p.suite = "libero10";
      p.execute_steps = 1;
      p.demos_hash = "0";
      const policies::learned::VlaNet net(p.model);
      p.params.resize(size_t(net.param_count()));
      net.Init(p.params.data(), 7);
      policies::learned::SavePolicy((tmp / "p.policy").string(), p);
      Put(root / "policy-file", "ok_tiny_flow.policy", core::ReadFile((tmp / "p.policy").string()));
    }

    // score-csv and score-export against the target's world: 30 episodes (ids 0-29, task
    // id % 10, length 5 + id % 4), window 2
    {
      std::string csv = "# method: seed, window: 2\nepisode_id,window,score\n";
      for (int id = 0; id < 30; ++id)
        for (int w = 0; w * 2 < 5 + id % 4; ++w) csv += std::to_string(id) + "," + std::to_string(w) + ",0.5\n";
      Put(root / "score-csv", "ok_all.csv", csv);
      Put(root / "score-csv", "header_only.csv", "episode_id,window,score\n");
    }
    fdb::fuzz::WriteScoreExportSeed((tmp / "export").string());
    Put(root / "score-export", "ok_export.json", core::ReadFile((tmp / "export" / "m.json").string()));
    Put(root / "score-export", "partial.json",
        nlohmann::json({{"format", "fdbench-scores"}, {"version", 1}, {"window", 2}, {"curves_file", "m.npy"},
                        {"label", "m"}, {"episodes", nlohmann::json::array()}, {"split", {{"seed", 0}}}, {"rows", nlohmann::json::object()}})
            .dump());

    // table-json: a small table
    {
      bench::Table t;
      t.id = "seed_table";
      t.title = "seed";
      t.columns = {{{"group", "a"}}, {{"group", "b"}}};
      t.rows = {{bench::TextCell("x"), bench::NumberCell(1.5, 0.25, 2)}};
      t.notes = {"n"};
      t.extra = nlohmann::json::array({{{"k", 1}}});
      Put(root / "table-json", "ok_table.json", bench::ToJson(t).dump());
    }

    // cli: newline-separated arguments
    Put(root / "cli", "ok_args.txt", "--suite\nlibero10\n--task\n0,3\n--episodes\n5\n--seed\n7\n--alpha\n0.1\n--quiet\n--scores\na.csv\n--scores\nb.csv");
    Put(root / "cli", "bad_int.txt", "--episodes\nfive");
  } catch (const Error& e) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", e.what());
    return 1;
  }
  fs::remove_all(tmp);
  std::printf("fuzz_seeds: wrote the seed corpora under %s\n", root.c_str());
  return 0;
}
