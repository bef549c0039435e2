// `fdbench paper --preset tiny` end to end (the CI run of issue 6): every table in every format,
// every figure, a report that headless Chromium loads without broken references, and a rerun
// that resumes from the caches and reproduces the same tables.
#include "bench/paper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "baselines/registry.h"
#include "core/error.h"
#include "core/dataset.h"
#include "core/dir_lock.h"
#include "core/files.h"
#include "detector/synthetic.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::vector<std::string> kTables = {
    "benchmark_stats",       "success_rates",    "table1_libero10",      "table2_vlabench",      "table3_xarm",
    "engine_shift",
    "ablation_architecture", "ablation_loss",    "ablation_uniform",     "ablation_margins",
    "ablation_window",       "ablation_onset_proxy", "ablation_thresholding", "detection_lag",
    "ablation_layers",       "latency",          "field_metrics",        "horizon_auroc",
    "ablation_patience",     "rate_intervals",
    "closed_loop_libero10-openvla-bc", "assistance_libero10-openvla-bc", "closed_loop_libero10-pi0-bc",
    "assistance_libero10-pi0-bc",      "closed_loop_vlabench-pi05-bc",   "assistance_vlabench-pi05-bc"};

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(core::ReadFile(p.string())); }

TEST(Paper, PresetsAndUnknownNames) {
  EXPECT_EQ(GetPreset("full").episodes_per_task, 50);
  EXPECT_EQ(GetPreset("full").seeds, 3);
  EXPECT_EQ(GetPreset("full").epochs, 300);
  EXPECT_LT(GetPreset("tiny").episodes_per_task, GetPreset("quick").episodes_per_task);
  EXPECT_EQ(GetPreset("full").vlabench_episodes_per_task, 0);  // the paper's 50 on every suite
  EXPECT_GT(GetPreset("quick").vlabench_episodes_per_task, GetPreset("quick").episodes_per_task);
  EXPECT_THAT([] { GetPreset("huge"); }, ::testing::ThrowsMessage<Error>(HasSubstr("tiny, quick, full")));
}

// The tiny preset's tables as the native Release build on AMD EPYC Zen 5 wrote them
// (tests/bench/paper_tiny_tables/, issue 21), compared cell for cell: every numeric cell equal,
// every row's method and family the same. The latency table and the closed-loop tables (their
// monitor latency column) are measured time and are not kept. Every optimised AVX-512 build with
// FMA must give them exactly. Elsewhere the learned policies' network products round with the
// vector width (learned_standins_test compares their episodes only on AVX-512), so their MuJoCo
// rollouts, and with them Tables 1 and 2 and every table over those datasets, diverge: such a
// build compares every table's rows, methods and families, and the numbers of the xArm tables
// (Table 3, the engine shift: the competence stand-in on Bullet and MuJoCo) only where it has
// FMA and is optimised without sanitizers (the Bullet rollouts diverge without FMA; README, "The
// same bytes on other builds and machines"); the test says so. A change that moves the tiny
// tables on purpose regenerates the folder:
//   build/fdbench paper --preset tiny --jobs 2 --out RUN &&
//   python3 scripts/compare_tables.py --write-reference RUN/results/tables tests/bench/paper_tiny_tables
void ExpectTablesAreTheNativeRecording(const fs::path& tables) {
#if defined(__FMA__) && defined(__OPTIMIZE__) && !defined(__SANITIZE_ADDRESS__)
  const bool xarm = true;  // the xArm tables' numbers
#else
  const bool xarm = false;
#endif
#if defined(__AVX512F__) && defined(__FMA__) && defined(__OPTIMIZE__) && !defined(__SANITIZE_ADDRESS__)
  const bool learned = true;  // the numbers of the tables over the learned policies' rollouts
#else
  const bool learned = false;
  std::printf("[ NOTE     ] not an optimised AVX-512 build with FMA: the tiny tables' numbers over the learned policies' "
              "rollouts are not compared with the native recording, only their rows, methods and families; the "
              "xArm tables' numbers %s\n", xarm ? "exactly" : "not at all");
#endif
  const fs::path ref = fs::path(FDB_SOURCE_DIR) / "tests" / "bench" / "paper_tiny_tables";
  ASSERT_TRUE(fs::is_directory(ref)) << ref;
  size_t files = 0, cells = 0;
  for (const auto& f : fs::directory_iterator(ref)) {
    if (f.path().extension() != ".json") continue;
    const std::string id = f.path().stem().string();
    const bool xarm_table = id == "table3_xarm" || id == "engine_shift";
    const bool numbers = xarm_table ? xarm : learned;
    ++files;
    ASSERT_TRUE(fs::exists(tables / f.path().filename())) << id << " was not written";
    const auto want = ReadJson(f.path()).at("rows"), got = ReadJson(tables / f.path().filename()).at("rows");
    ASSERT_EQ(got.size(), want.size()) << id;
    for (size_t r = 0; r < want.size(); ++r) {
      ASSERT_EQ(got[r].size(), want[r].size()) << id << " row " << r;
      const std::string label = want[r][0].at("text").get<std::string>();
      // a row of the statistics tables over one xArm dataset (Bullet, or CUBE on MuJoCo)
      const bool xarm_row = label.rfind("kitchen", 0) == 0 || label.rfind("cube-", 0) == 0;
      for (size_t k = 0; k < want[r].size(); ++k) {
        const auto &w = want[r][k], g = got[r][k];
        if (k < 2) {  // method and family, or the dataset's name
          EXPECT_EQ(g.at("text"), w.at("text")) << id << " row " << r << " column " << k;
          continue;
        }
        if (!(xarm_row ? xarm : numbers)) continue;
        if (w.at("mean").is_null()) {  // a text-only cell
          EXPECT_EQ(g.at("text"), w.at("text")) << id << " row " << r << " column " << k;
          continue;
        }
        ++cells;
        EXPECT_EQ(g.at("mean").get<double>(), w.at("mean").get<double>())
            << id << " row " << r << " (" << label << ") column " << k << " differs from the native recording in " << ref
            << "; if the change meant to move the tiny tables, regenerate it (see ExpectTablesAreTheNativeRecording)";
      }
    }
  }
  EXPECT_GE(files, 20u);
  // a build that compares no numbers (no FMA, or sanitizers) must have compared none, not fail
  if (learned) EXPECT_GT(cells, 1000u);
  else if (xarm) EXPECT_GT(cells, 100u);
  else EXPECT_EQ(cells, 0u);
}

TEST(Paper, TinyPresetWritesEveryTableFigureAndACheckedReport) {
  // FDB_KEEP_PAPER_TINY (set by ctest): the run happens there and is kept for mpi.paper, which
  // runs the same preset on 2 MPI ranks and compares every file with this one's
  const char* keep = std::getenv("FDB_KEEP_PAPER_TINY");
  const fs::path root = keep && *keep ? fs::path(keep) : fs::temp_directory_path() / ("fdb_paper_" + core::TempSuffix());
  fs::remove_all(root);
  PaperConfig c;
  c.preset = GetPreset("tiny");
  c.run_dir = (root / "run").string();
  c.results_dir = (root / "results").string();
  c.jobs = 2;
  c.quiet = true;
  const PaperSummary s = RunPaper(c);
  EXPECT_EQ(s.errors, 0);
  EXPECT_EQ(s.tables, int(kTables.size()));
  ExpectTablesAreTheNativeRecording(root / "results" / "tables");
  for (const auto& id : kTables)
    for (const char* ext : {".md", ".tex", ".csv", ".json"})
      EXPECT_TRUE(fs::exists(root / "results" / "tables" / (id + ext))) << id << ext;
  const auto t1 = ReadJson(root / "results" / "tables" / "table1_libero10.json");
  EXPECT_EQ(t1.at("rows").size(), 16u);              // Hide-and-Seek and 15 baselines
  EXPECT_EQ(t1.at("columns").size(), 2u + 12u);      // method, family, 2 policies x 6
  // pi0 has no token statistics: those rows say so instead of disappearing
  const std::string t1_text = t1.dump();
  EXPECT_THAT(t1_text, HasSubstr("no token statistics"));
  // Table 3: the paper's eight methods on the xArm's two suites (Bullet), 3 seen + 1 unseen task
  const auto t3 = ReadJson(root / "results" / "tables" / "table3_xarm.json");
  EXPECT_EQ(t3.at("rows").size(), 8u);
  EXPECT_EQ(t3.at("columns").size(), 2u + 12u);  // method, family, 2 suites x 6
  EXPECT_EQ(t3.at("rows")[0][0].at("text"), "Hide-and-Seek (ours)");
  // the engine shift: the same eight methods, fitted on one engine's CUBE rollouts and scored on
  // both; its Bullet-on-Bullet cells are Table 3's CUBE cells
  const auto es = ReadJson(root / "results" / "tables" / "engine_shift.json");
  ASSERT_EQ(es.at("rows").size(), 8u);
  EXPECT_EQ(es.at("columns").size(), 2u + 8u);  // method, family, 4 directions x (seen, unseen)
  for (size_t r = 0; r < 8; ++r) {
    EXPECT_EQ(es.at("rows")[r][0].at("text"), t3.at("rows")[r][0].at("text"));
    EXPECT_EQ(es.at("rows")[r][2].dump(), t3.at("rows")[r][2].dump()) << r;  // bACC seen
    EXPECT_EQ(es.at("rows")[r][3].dump(), t3.at("rows")[r][5].dump()) << r;  // bACC unseen
  }
  const auto stats = ReadJson(root / "results" / "tables" / "benchmark_stats.json");
  ASSERT_EQ(stats.at("rows").size(), 6u);
  EXPECT_EQ(stats.at("rows")[5][0].at("text"), "cube-mujoco-openvla");
  EXPECT_EQ(stats.at("rows")[3][0].at("text"), "cube-openvla");
  EXPECT_EQ(stats.at("rows")[3][1].at("text"), "4");
  EXPECT_EQ(stats.at("rows")[3][9].at("text").get<std::string>().substr(0, 2), "6 ");  // eval unseen: 1 task
  // detection lag: a row with a measured Delta t has detected some failures, so its share of
  // detected failures is positive and at most 1 (each policy: Delta t, detection time, share)
  const auto lag = ReadJson(root / "results" / "tables" / "detection_lag.json");
  int lag_rows = 0;
  for (const auto& row : lag.at("rows"))
    for (size_t c = 1; c + 2 < row.size(); c += 3) {
      if (row[c].at("mean").is_null()) continue;
      ++lag_rows;
      ASSERT_FALSE(row[c + 2].at("mean").is_null()) << row.dump();
      EXPECT_GT(row[c + 2].at("mean").get<double>(), 0.0) << row.dump();
      EXPECT_LE(row[c + 2].at("mean").get<double>(), 1.0) << row.dump();
    }
  EXPECT_GT(lag_rows, 0);
  // the field's metrics: one row per method; AUROC, PR-AUC in [0, 1]; the patience ablation's
  // k = 1 is Table 1's rule, so Hide-and-Seek's cell is the mean of its seen and unseen bACC
  const auto field = ReadJson(root / "results" / "tables" / "field_metrics.json");
  ASSERT_EQ(field.at("rows").size(), 16u);
  EXPECT_EQ(field.at("columns").size(), 1u + 3u * 6u);
  // (an AUROC is undefined, "–", where the tiny split's episodes there are of one class: the
  // learned openvla-bc's unseen tasks are all failures)
  int defined = 0;
  for (size_t dataset = 0; dataset < 3; ++dataset)
    for (size_t c = 1; c <= 4; ++c) {
      const auto& cell = field.at("rows")[0][6 * dataset + c];
      if (cell.at("mean").is_null()) {
        EXPECT_EQ(cell.at("text"), "–") << cell.dump();
        continue;
      }
      ++defined;
      EXPECT_GE(cell.at("mean").get<double>(), 0.0);
      EXPECT_LE(cell.at("mean").get<double>(), 1.0);
    }
  EXPECT_GE(defined, 8);
  EXPECT_THAT(field.at("rows")[0][5].at("text").get<std::string>(), ::testing::StartsWith("["));
  const auto patience = ReadJson(root / "results" / "tables" / "ablation_patience.json");
  ASSERT_EQ(patience.at("rows").size(), 16u);
  int compared = 0;
  for (size_t d = 0; d < 2; ++d) {  // Table 1's two policies; undefined where a bACC is
    const auto &seen = t1.at("rows")[0][2 + 6 * d].at("mean"), &unseen = t1.at("rows")[0][5 + 6 * d].at("mean");
    const auto& k1 = patience.at("rows")[0][1 + 3 * d].at("mean");
    if (seen.is_null() || unseen.is_null()) {
      EXPECT_TRUE(k1.is_null()) << d;
      continue;
    }
    ++compared;
    EXPECT_NEAR(k1.get<double>(), 0.5 * (seen.get<double>() + unseen.get<double>()), 1e-9) << d;
  }
  EXPECT_GE(compared, 1);
  EXPECT_EQ(ReadJson(root / "results" / "tables" / "horizon_auroc.json").at("rows").size(), 16u);
  // Wilson intervals hold their rate: Hide-and-Seek's seen TPR lies inside its interval
  const auto rates = ReadJson(root / "results" / "tables" / "rate_intervals.json");
  ASSERT_EQ(rates.at("rows").size(), 16u);
  const auto& tpr = rates.at("rows")[0][1];
  ASSERT_FALSE(tpr.at("mean").is_null()) << tpr.dump();
  double lo = 0, hi = 0;
  ASSERT_EQ(std::sscanf(tpr.at("text").get<std::string>().c_str(), "%*f [%lf, %lf]", &lo, &hi), 2) << tpr.dump();
  EXPECT_LE(lo, tpr.at("mean").get<double>());
  EXPECT_GE(hi, tpr.at("mean").get<double>());
  // the closed loop: takeover on fresh episodes (collection seed 1) of the preset's 2 tasks, one
  // row per method and alpha between "no monitor" and the oracle; Hide-and-Seek first, then one
  // baseline per family; the outcome counts add up
  const Preset tiny = GetPreset("tiny");
  for (const char* name : {"libero10-openvla-bc", "libero10-pi0-bc", "vlabench-pi05-bc"}) {
    const auto cl = ReadJson(root / "run" / "closed_loop" / name / "closed_loop.json");
    EXPECT_EQ(cl.at("config").at("seed"), 1);
    EXPECT_EQ(cl.at("config").at("on_alarm"), "takeover");
    EXPECT_EQ(cl.at("episodes").size(), tiny.closed_loop_tasks.size() * size_t(tiny.closed_loop_episodes));
    const auto& sum = cl.at("summary");
    EXPECT_EQ(sum.at("necessary").get<int>() + sum.at("unnecessary").get<int>() + sum.at("missed").get<int>() +
                  sum.at("clean").get<int>(), sum.at("episodes").get<int>());
    const auto methods = cl.at("config").at("sweep_methods");
    EXPECT_GE(methods.size(), 2u) << name;  // at least the OOD and classifier families
    std::set<std::string> families;
    for (const auto& m : methods) families.insert(baselines::FindMethod(m.get<std::string>()).family);
    EXPECT_EQ(families.size(), methods.size()) << name;
    const auto a = ReadJson(root / "results" / "tables" / (std::string("assistance_") + name + ".json"));
    const auto& rows = a.at("rows");
    ASSERT_GE(rows.size(), 2u + tiny.closed_loop_alphas.size());
    EXPECT_EQ(rows.front()[0].at("text"), "no monitor");
    EXPECT_EQ(rows.back()[0].at("text"), "oracle at onset");
    EXPECT_EQ(rows[1][0].at("text"), "Hide-and-Seek (ours)");
    EXPECT_THAT(a.dump(), HasSubstr("strongest of each family"));
    EXPECT_TRUE(fs::exists(root / "results" / "figures" / (std::string("assistance_") + name + ".png"))) << name;
  }
  for (const char* fig : {"tradeoff_libero10-openvla-bc.png", "tradeoff_libero10-pi0-bc.png", "tradeoff_vlabench-pi05-bc.png",
                          "dynamics_libero10-openvla-bc.png", "latent_libero10-openvla-bc.png", "margin_heatmap.png",
                          "window_size.png", "layers.png"})
    EXPECT_TRUE(fs::exists(root / "results" / "figures" / fig)) << fig;
  int strips = 0;
  for (auto& f : fs::directory_iterator(root / "results" / "figures"))
    strips += f.path().filename().string().rfind("strip_", 0) == 0;
  EXPECT_GE(strips, 1);
  EXPECT_TRUE(fs::exists(root / "results" / "index.html"));
  EXPECT_EQ(ReadJson(root / "results" / "provenance.json").at("preset"), "tiny");
  // the learned stand-ins by default (issue 16); the xArm's suites keep the competence stand-in
  EXPECT_EQ(ReadJson(root / "results" / "provenance.json").at("policies"), "learned");
  EXPECT_EQ(stats.at("rows")[0][0].at("text"), "libero10-openvla-bc");
  EXPECT_EQ(stats.at("rows")[2][0].at("text"), "vlabench-pi05-bc");
  // score exports: one per method and seed
  EXPECT_TRUE(fs::exists(root / "run" / "scores" / "libero10-openvla-bc" / "seed0" / "hide-and-seek.json"));
  std::string cmd = std::string(FDB_SOURCE_DIR) + "/scripts/check-report.sh " + (root / "results" / "index.html").string();
  for (const auto& id : kTables) cmd += " " + id;
  const fs::path check_log = root.string() + ".check.log";  // beside the run, not in it
  cmd += " > " + check_log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << core::ReadFile(check_log.string());
  fs::remove(check_log);

  // a rerun resumes: nothing is collected or fitted again (no new cache entry, episode arrays
  // untouched), and the tables are the same
  auto cache_files = [&] {
    size_t n = 0;
    for (auto& f : fs::recursive_directory_iterator(root / "run" / "cache")) n += f.is_regular_file();
    return n;
  };
  const size_t cached = cache_files();
  const auto manifest = root / "run" / "data" / "libero10-openvla-bc" / "ep_000000" / "embeddings.npy";
  const auto manifest_time = fs::last_write_time(manifest);
  const auto closed_loop = root / "run" / "closed_loop" / "libero10-pi0-bc" / "closed_loop.json";
  const auto closed_loop_time = fs::last_write_time(closed_loop);
  const double method_seconds = ReadJson(root / "results" / "provenance.json").at("method_seconds").get<double>();
  EXPECT_GT(method_seconds, 0.0);
  const PaperSummary again = RunPaper(c);
  EXPECT_EQ(again.errors, 0);
  // the rerun's methods all come from the cache: it reports their recorded cost, not its own
  EXPECT_EQ(ReadJson(root / "results" / "provenance.json").at("method_seconds").get<double>(), method_seconds);
  EXPECT_EQ(cache_files(), cached);
  EXPECT_EQ(fs::last_write_time(manifest), manifest_time);
  EXPECT_EQ(fs::last_write_time(closed_loop), closed_loop_time);  // the closed loop is not run again
  EXPECT_EQ(ReadJson(root / "results" / "tables" / "table1_libero10.json").at("rows"), t1.at("rows"));
  if (!(keep && *keep)) fs::remove_all(root);
}

}  // namespace
}  // namespace fdb::bench

namespace fdb::bench {
namespace {

// `fdbench eval --data DIR` on a dataset of 8 synthetic tasks (as a converted real dataset
// would be): the task count needs explicit seen / unseen counts, and the run writes its table
// and the score exports.
// a dataset of 8 synthetic tasks (as a converted real dataset would be), 12 episodes each, of
// embedding width `dim`, its tasks named <task>0..<task>7
void WriteUserDataset(const fs::path& dir, int dim = 16, const std::string& task = "task") {
  detector::SyntheticOptions o;
  o.episodes = 8 * 12;
  o.dim = dim;
  o.seed = 5;
  auto eps = detector::MakeSyntheticEpisodes(o);
  core::DatasetInfo info;
  info.suite = "user";
  info.policy = "replay";
  info.embed_dim = dim;
  info.action_dim = 7;
  info.control_hz = 10;
  for (int t = 0; t < 8; ++t) info.tasks.push_back({t, task + std::to_string(t), "do task " + std::to_string(t)});
  // no raw action samples, but the recorder's per-step cluster entropy (as real OpenVLA data)
  info.sample_stat_names = {"action/total_var", "action/entropy_linkage.05"};
  core::DatasetWriter w(dir.string(), info);
  for (size_t i = 0; i < eps.size(); ++i) {
    eps[i].task = int(i) % 8;
    eps[i].actions = core::MatrixF::Zero(eps[i].length, 7);
    core::MatrixF stats(eps[i].length, 2);
    for (int t = 0; t < eps[i].length; ++t) stats(t, 0) = 1.f, stats(t, 1) = std::abs(eps[i].embeddings(t, 0));
    eps[i].sample_stats = core::Episode::SampleStats{info.sample_stat_names, stats};
    w.Write(eps[i]);
  }
}

TEST(Eval, RunsTheProtocolOnAUserDatasetWithExplicitTaskCounts) {
  const fs::path root = fs::temp_directory_path() / ("fdb_eval_" + core::TempSuffix());
  WriteUserDataset(root / "data");
  EvalConfig c;
  c.data = (root / "data").string();
  c.preset = GetPreset("tiny");
  c.methods = {"hide-and-seek", "mahalanobis", "stac", "cluster-entropy"};
  c.run_dir = (root / "run").string();
  c.results_dir = (root / "results").string();
  c.quiet = true;
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("give the split explicitly")));
  c.protocol = ProtocolConfig{6, 2};
  const PaperSummary s = RunEval(c);
  EXPECT_EQ(s.errors, 0);
  const auto t = ReadJson(root / "results" / "tables" / "eval_data.json");
  ASSERT_EQ(t.at("rows").size(), 4u);
  EXPECT_THAT(t.dump(), HasSubstr("no action samples"));  // STAC: skipped with its reason
  EXPECT_TRUE(fs::exists(root / "run" / "scores" / "data" / "seed0" / "hide-and-seek.json"));
  EXPECT_TRUE(fs::exists(root / "run" / "scores" / "data" / "seed0" / "mahalanobis.npy"));
  // cluster-entropy ran from the recorded column (a skipped method exports no scores)
  EXPECT_TRUE(fs::exists(root / "run" / "scores" / "data" / "seed0" / "cluster-entropy.npy"));
  EXPECT_FALSE(fs::exists(root / "run" / "scores" / "data" / "seed0" / "stac.npy"));
  // tuning on seen tasks (the full preset's path): each baseline's search space is tried and
  // the choice is recorded; the table still has one row per method
  c.preset.tune = true;
  // (cluster-entropy's eps 0.01 / 0.1 / 0.5 have no recorded column: those tries fail and
  // tuning keeps 0.05)
  c.methods = {"mahalanobis", "knn", "cluster-entropy"};
  c.results_dir = (root / "results_tuned").string();
  EXPECT_EQ(RunEval(c).errors, 0);
  const auto tuned = ReadJson(root / "results_tuned" / "tables" / "eval_data.json");
  EXPECT_EQ(tuned.at("rows").size(), 3u);
  EXPECT_THAT(tuned.dump(), HasSubstr("cluster-entropy: {\\\"eps\\\":0.05}"));
  EXPECT_THAT(tuned.at("caption").get<std::string>(), HasSubstr("tuned on seen tasks"));
  c.methods = {"no-such-method"};
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("no-such-method")));
  fs::remove_all(root);
}

// `eval --eval-data` (the engine shift): fitted on --data, scored on another dataset of the same
// tasks. On an exact copy of --data every cell is the plain evaluation's; a dataset of other
// tasks or another embedding width is refused, naming it.
TEST(Eval, EvalDataScoresAnotherDatasetOfTheSameTasks) {
  const fs::path root = fs::temp_directory_path() / ("fdb_evaldata_" + core::TempSuffix());
  WriteUserDataset(root / "data");
  fs::copy(root / "data", root / "copy", fs::copy_options::recursive);
  EvalConfig c;
  c.data = (root / "data").string();
  c.preset = GetPreset("tiny");
  c.protocol = ProtocolConfig{6, 2};
  c.methods = {"mahalanobis", "knn"};
  c.run_dir = (root / "run").string();
  c.results_dir = (root / "results").string();
  c.quiet = true;
  ASSERT_EQ(RunEval(c).errors, 0);
  const auto plain = ReadJson(root / "results" / "tables" / "eval_data.json");
  c.eval_data = (root / "copy").string();
  c.run_dir = (root / "run_shift").string();
  c.results_dir = (root / "results_shift").string();
  ASSERT_EQ(RunEval(c).errors, 0);
  const auto shifted = ReadJson(root / "results_shift" / "tables" / "eval_data-to-copy.json");
  ASSERT_EQ(shifted.at("rows").size(), 2u);
  EXPECT_EQ(shifted.at("rows").dump(), plain.at("rows").dump());
  // another dataset's tasks, or another width
  WriteUserDataset(root / "narrow", 8);
  WriteUserDataset(root / "renamed", 16, "job");
  c.eval_data = (root / "renamed").string();
  c.run_dir = (root / "run_renamed").string();
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("task 0 is 'job0'")));
  c.eval_data = (root / "narrow").string();
  c.run_dir = (root / "run_narrow").string();
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("dimension 8")));
  c.scores = {"x.csv"};
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("--scores cannot be combined")));
  fs::remove_all(root);
}

// Outside methods' scores (`eval --scores`): fdbench's own export of a baseline, read back, gives
// exactly the built-in row; a CSV detector joins every table; bad files fail naming the file and
// the episode, before any fit.
TEST(Eval, OutsideScoresJoinTheTablesAndBadFilesAreRefused) {
  const fs::path root = fs::temp_directory_path() / ("fdb_scores_" + core::TempSuffix());
  WriteUserDataset(root / "data");
  EvalConfig c;
  c.data = (root / "data").string();
  c.preset = GetPreset("tiny");
  c.protocol = ProtocolConfig{6, 2};
  c.methods = {"mahalanobis"};
  c.run_dir = (root / "run").string();
  c.results_dir = (root / "results").string();
  c.quiet = true;
  ASSERT_EQ(RunEval(c).errors, 0);
  const std::string exported = (root / "run" / "scores" / "data" / "seed0" / "mahalanobis.json").string();
  ASSERT_TRUE(fs::exists(exported));

  // a CSV detector: the mean of embedding dimension 0 over each window of 4 steps
  const core::Dataset ds = core::OpenDataset(c.data);
  std::string csv = "# method: dim0 mean, window: 4\nepisode_id,window,score\n";
  for (const core::EpisodeMeta& m : ds.metas) {
    const core::Episode e = core::LoadEpisode(ds, m);
    for (int w = 0; w * 4 < e.length; ++w) {
      double sum = 0;
      int n = 0;
      for (int t = w * 4; t < std::min(e.length, w * 4 + 4); ++t, ++n) sum += e.embeddings(t, 0);
      csv += std::to_string(m.id) + "," + std::to_string(w) + "," + std::to_string(sum / n) + "\n";
    }
  }
  const std::string good = (root / "dim0.csv").string();
  core::WriteFileAtomic(good, csv);

  c.results_dir = (root / "results_outside").string();
  c.scores = {exported, good};
  ASSERT_EQ(RunEval(c).errors, 0);
  const auto t = ReadJson(root / "results_outside" / "tables" / "eval_data.json");
  ASSERT_EQ(t.at("rows").size(), 3u);
  EXPECT_EQ(t.at("rows")[2][0].at("text"), "dim0 mean");
  EXPECT_EQ(t.at("rows")[2][1].at("text"), "outside (--scores)");
  // the export read back is the built-in Mahalanobis row, cell for cell
  for (size_t k = 2; k < t.at("rows")[0].size(); ++k) EXPECT_EQ(t.at("rows")[1][k], t.at("rows")[0][k]) << k;
  EXPECT_EQ(ReadJson(root / "results_outside" / "tables" / "field_metrics.json").at("rows").size(), 3u);

  // bad files: each error names the file and what is wrong
  auto refused = [&](const std::string& text, const std::string& what) {
    const std::string bad = (root / "bad.csv").string();
    core::WriteFileAtomic(bad, text);
    c.scores = {bad};
    try {
      RunEval(c);
      ADD_FAILURE() << "accepted a file with " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.csv")) << what;
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  const std::string first_id = std::to_string(ds.metas[0].id);
  refused(csv + "999,0,0.5\n", "episode 999 is not in the dataset");
  refused(csv + first_id + ",0,0.1\n", "given twice");
  refused(csv + first_id + ",99,0.1\n", "windows given, expected windows 0..");
  refused("# method: x, colour: red\n", "unknown key 'colour'");
  refused("episode_id,window,score\n" + first_id + ",0,nan\n", "not finite");
  refused("episode_id,window,score\n1,2\n", "expected three fields");
  // no rows at all: the first episode the protocol needs is named
  refused("episode_id,window,score\n", "has no scores (the protocol evaluates it)");
  c.scores = {(root / "nope.csv").string()};
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("nope.csv")));
  c.scores = {(root / "dim0.txt").string()};
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("a score file is a .csv")));
  // one process per run folder: the second names the holder
  {
    const core::DirLock held(c.run_dir, "run folder");
    c.scores = {good};
    EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("pid " + std::to_string(::getpid()))));
  }
  EXPECT_EQ(RunEval(c).errors, 0);  // released

  // --methods none: only the outside rows, the same numbers
  c.methods = {"none"};
  c.scores = {exported, good};
  c.results_dir = (root / "results_none").string();
  ASSERT_EQ(RunEval(c).errors, 0);
  const auto only = ReadJson(root / "results_none" / "tables" / "eval_data.json");
  ASSERT_EQ(only.at("rows").size(), 2u);
  EXPECT_EQ(only.at("rows")[0], t.at("rows")[1]);
  EXPECT_EQ(only.at("rows")[1], t.at("rows")[2]);
  c.scores = {};
  EXPECT_THAT([&] { RunEval(c); }, ::testing::ThrowsMessage<Error>(HasSubstr("--methods none leaves nothing to evaluate")));
  fs::remove_all(root);
}

}  // namespace
}  // namespace fdb::bench
