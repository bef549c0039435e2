#include "policies/replay/replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/npy.h"
#include "tests/core/test_util.h"

namespace fdb::policies {
namespace {

namespace fs = std::filesystem;
using core::Dataset;
using core::DatasetInfo;
using core::Episode;
using core::MatrixF;
using core::TensorF;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kSource = FDB_SOURCE_DIR;
const std::string kConverter = kSource + "/scripts/convert_safe.py";
const std::string kMakeInputs = kSource + "/tests/replay/make_inputs.py";

using core::testing::ErrorOf;
using core::testing::TempDir;

std::string ReadText(const std::string& path) { return core::testing::ReadBytes(path); }

// $FDB_PYTHON, else /usr/bin/python3; "" when it cannot import numpy
const std::string& Python() {
  static const std::string py = [] {
    const char* env = std::getenv("FDB_PYTHON");
    const std::string p = env && *env ? env : "/usr/bin/python3";
    return std::system((p + " -c 'import numpy' > /dev/null 2>&1").c_str()) == 0 ? p : "";
  }();
  return py;
}

#define REQUIRE_PYTHON()                                                        \
  do {                                                                          \
    if (Python().empty()) GTEST_SKIP() << "no python with numpy ($FDB_PYTHON)"; \
  } while (0)

struct RunResult {
  int rc = -1;
  std::string err;  // stderr
};

RunResult Sh(const std::string& cmd, const std::string& err_file) {
  const int status = std::system((cmd + " 2> " + err_file).c_str());
  RunResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadText(err_file);
  return r;
}

// the converter, with torch made unimportable: numpy inputs must never need it
RunResult Convert(const TempDir& tmp, const std::string& args) {
  const std::string cmd = Python() +
                          " -c \"import sys, runpy; sys.modules['torch'] = None; "
                          "sys.argv = ['convert_safe.py'] + sys.argv[1:]; "
                          "runpy.run_path('" +
                          kConverter + "', run_name='__main__')\" " + args;
  return Sh(cmd, tmp / "convert.err");
}

RunResult ConvertLayout(const TempDir& tmp, const std::string& layout, const std::string& args) {
  return Convert(tmp, layout + " " + args);
}

void MakeInputs(const TempDir& tmp, const std::string& layout, const std::string& dir,
                const std::string& variant = "ok") {
  const RunResult r =
      Sh(Python() + " " + kMakeInputs + " " + layout + " " + dir + " " + variant, tmp / "make.err");
  ASSERT_EQ(r.rc, 0) << r.err;
}

// --- the synthetic values of tests/replay/make_inputs.py (keep in sync) ---

constexpr int kOvD = 16, kOvK = 7;
struct OvEpisode {
  int task, idx;
  bool success;
};
const OvEpisode kOv[] = {{0, 0, true}, {0, 1, false}, {1, 0, false}, {2, 3, true}};
float OvHidden(int e, int t, int k, int j) { return e * 10.f + t + j / 16.f + k / 4.f; }
float OvAction(int e, int t, int c) { return e + t * 0.5f + c * 0.125f; }

constexpr int kPiD = 8, kPiH = 10, kPiA = 7, kPiS = 3, kReplan = 5;
struct PiEpisode {
  int task, idx;
  bool success;
  int inferences;
};
const PiEpisode kPi[] = {{0, 0, true, 2}, {1, 0, false, 3}, {1, 1, true, 4}};
float PiHidden(int e, int i, int s, int h, int j) {
  return s * 1000.f + e * 10.f + i + h / 4.f + j / 16.f;
}
float PiChunk(int e, int i, int h, int a) { return e + i * 0.5f + h / 8.f + a / 64.f; }

void ExpectSameMatrix(const MatrixF& a, const MatrixF& b, const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  EXPECT_TRUE(a == b) << what;
}

void ExpectSameEpisode(const Episode& a, const Episode& b) {
  const std::string w = "episode " + std::to_string(a.id);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.task, b.task) << w;
  EXPECT_EQ(a.seed, b.seed) << w;
  EXPECT_EQ(a.success, b.success) << w;
  EXPECT_EQ(a.length, b.length) << w;
  EXPECT_EQ(a.onset_step, b.onset_step) << w;
  EXPECT_EQ(a.failure_type, b.failure_type) << w;
  EXPECT_EQ(a.video, b.video) << w;
  ExpectSameMatrix(a.embeddings, b.embeddings, w + " embeddings");
  ExpectSameMatrix(a.actions, b.actions, w + " actions");
  ASSERT_EQ(a.layers.has_value(), b.layers.has_value()) << w;
  if (a.layers) {
    EXPECT_EQ(a.layers->shape, b.layers->shape) << w;
    EXPECT_EQ(a.layers->data, b.layers->data) << w;
  }
  ASSERT_EQ(a.samples.has_value(), b.samples.has_value()) << w;
  if (a.samples) {
    EXPECT_EQ(a.samples->shape, b.samples->shape) << w;
    EXPECT_EQ(a.samples->data, b.samples->data) << w;
  }
  EXPECT_EQ(a.inference_steps, b.inference_steps) << w;
  ASSERT_EQ(a.token_prob.has_value(), b.token_prob.has_value()) << w;
  if (a.token_prob) {
    ExpectSameMatrix(*a.token_prob, *b.token_prob, w + " token_prob");
    ExpectSameMatrix(*a.token_entropy, *b.token_entropy, w + " token_entropy");
  }
  ASSERT_EQ(a.sample_stats.has_value(), b.sample_stats.has_value()) << w;
  if (a.sample_stats) {
    EXPECT_EQ(a.sample_stats->names, b.sample_stats->names) << w;
    ExpectSameMatrix(a.sample_stats->values, b.sample_stats->values, w + " sample_stats");
  }
}

// the replay loader and core's loader agree on every episode
void ExpectLoadersAgree(const ReplayData& data) {
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    ExpectSameEpisode(data.episodes[i], core::LoadEpisode(data.dataset, data.dataset.metas[i]));
  }
}

// --- OpenVLA layout ---

TEST(ConverterTest, OpenVlaConvertsAndLoads) {
  REQUIRE_PYTHON();
  TempDir tmp;
  MakeInputs(tmp, "openvla", tmp / "in");
  const RunResult r = ConvertLayout(tmp, "openvla", tmp / "in" + " " + tmp / "out");
  ASSERT_EQ(r.rc, 0) << r.err;
  // a CSV without its pickle is skipped with a warning that names it
  EXPECT_THAT(r.err, HasSubstr("task3--ep0--succ1.csv: skipped"));

  const ReplayData data = LoadReplay(tmp / "out");
  const DatasetInfo& info = data.dataset.info;
  EXPECT_EQ(info.policy, "openvla");
  EXPECT_EQ(info.embed_dim, kOvD);
  EXPECT_EQ(info.action_dim, 7);
  ASSERT_EQ(info.tasks.size(), 3u);
  EXPECT_EQ(info.tasks[2].id, 2);
  EXPECT_EQ(info.tasks[2].instruction, "do task 2");
  EXPECT_EQ(info.provenance["pool"], "mean");
  const std::vector<std::string> stat_names = {"action/total_var", "action/entropy_linkage.05"};
  EXPECT_EQ(info.sample_stat_names, stat_names);
  EXPECT_EQ(info.provenance["sample_statistics"], json(stat_names));
  ASSERT_EQ(data.episodes.size(), 4u);
  for (int e = 0; e < 4; ++e) {
    const Episode& ep = data.episodes[static_cast<size_t>(e)];
    const int T = 6 + e;
    EXPECT_EQ(ep.id, e);
    EXPECT_EQ(ep.task, kOv[e].task);
    EXPECT_EQ(ep.success, kOv[e].success);
    EXPECT_EQ(ep.length, T);
    EXPECT_EQ(info.provenance["episodes"][static_cast<size_t>(e)]["episode_idx"], kOv[e].idx);
    ASSERT_EQ(ep.embeddings.rows(), T);
    for (int t = 0; t < T; ++t) {
      for (int j = 0; j < kOvD; ++j) {
        // mean over the 7 token positions: k / 4 averages to 0.75
        ASSERT_EQ(ep.embeddings(t, j), OvHidden(e, t, 0, j) + 0.75f) << e << " " << t << " " << j;
      }
      for (int c = 0; c < 7; ++c) ASSERT_EQ(ep.actions(t, c), OvAction(e, t, c));
      ASSERT_TRUE(ep.token_prob && ep.token_entropy);
      for (int k = 0; k < kOvK; ++k) {
        ASSERT_EQ((*ep.token_prob)(t, k), 0.5f + k / 64.f);
        ASSERT_EQ((*ep.token_entropy)(t, k), k / 8.f + t / 2.f);
      }
    }
    EXPECT_FALSE(ep.layers);
    EXPECT_FALSE(ep.samples);
    ASSERT_TRUE(ep.sample_stats);
    EXPECT_EQ(ep.sample_stats->names, stat_names);
    ASSERT_EQ(ep.sample_stats->values.rows(), T);
    for (int t = 0; t < T; ++t) {
      ASSERT_EQ(ep.sample_stats->values(t, 0), float(0.01 * t)) << e << " " << t;
      ASSERT_EQ(ep.sample_stats->values(t, 1), 0.25f * t + e) << e << " " << t;
    }
  }
  EXPECT_EQ(data.episodes[0].video, "videos/ep_000000.mp4");
  EXPECT_EQ(ReadText(tmp / "out/videos/ep_000000.mp4"), "not really a video");
  EXPECT_EQ(data.episodes[1].video, "");
  ExpectLoadersAgree(data);
  // 3 tasks: the paper's 7 + 3 split needs explicit counts
  EXPECT_THAT(ErrorOf([&] { ResolveSplit(data.dataset, std::nullopt); }),
              HasSubstr("give the split explicitly"));
  const SplitSpec s = ResolveSplit(data.dataset, SplitSpec{2, 1});
  EXPECT_EQ(s.seen, 2);
}

TEST(ConverterTest, OpenVlaPoolOptions) {
  REQUIRE_PYTHON();
  TempDir tmp;
  MakeInputs(tmp, "openvla", tmp / "in");
  for (const std::string pool : {"max", "last", "none"}) {
    const std::string out = tmp / ("out_" + pool);
    const RunResult r =
        ConvertLayout(tmp, "openvla", tmp / "in" + " " + out + " --pool " + pool + " --no-videos");
    ASSERT_EQ(r.rc, 0) << r.err;
    const ReplayData data = LoadReplay(out);
    for (int e = 0; e < 4; ++e) {
      const Episode& ep = data.episodes[static_cast<size_t>(e)];
      EXPECT_EQ(ep.video, "");
      for (int t = 0; t < ep.length; ++t) {
        for (int j = 0; j < kOvD; ++j) {
          // max and last both pick token 6 here; none keeps the mean as the embedding
          const float want = OvHidden(e, t, 0, j) + (pool == "none" ? 0.75f : 1.5f);
          ASSERT_EQ(ep.embeddings(t, j), want) << pool;
        }
      }
      ASSERT_EQ(ep.layers.has_value(), pool == "none");
      if (ep.layers) {
        ASSERT_EQ(ep.layers->shape, (std::vector<int64_t>{ep.length, kOvK, kOvD}));
        for (int t = 0; t < ep.length; ++t) {
          for (int k = 0; k < kOvK; ++k) {
            for (int j = 0; j < kOvD; ++j)
              ASSERT_EQ(ep.layers->at({t, k, j}), OvHidden(e, t, k, j));
          }
        }
      }
    }
    ExpectLoadersAgree(data);
  }
}

struct ErrorCase {
  const char* layout;
  const char* variant;
  const char* file;   // the input named in the message
  const char* field;  // the field named in the message
  const char* what;   // what is wrong
};

class ConverterErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(ConverterErrorTest, FailsWithNamedFileAndNothingPublished) {
  REQUIRE_PYTHON();
  const ErrorCase& c = GetParam();
  TempDir tmp;
  MakeInputs(tmp, c.layout, tmp / "in", c.variant);
  const RunResult r = Convert(tmp, std::string(c.layout) + " " + tmp / "in" + " " + tmp / "out");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_THAT(r.err, AllOf(HasSubstr("error: " + tmp / "in/" + c.file + ": " + c.field + ": "),
                           HasSubstr(c.what)));
  // no partial output: the folder the converter created is gone
  EXPECT_FALSE(fs::exists(tmp / "out")) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, ConverterErrorTest,
    ::testing::Values(
        ErrorCase{"openvla", "dim_mismatch", "task1--ep0--succ0.pkl", "hidden_states",
                  "embedding dimensions differ between episodes: d = 8 here but 16"},
        ErrorCase{"openvla", "no_label", "task2--ep3.pkl", "episode_success",
                  "missing success label"},
        ErrorCase{"openvla", "csv_rows", "task1--ep0--succ0.csv", "rows",
                  "array lengths disagree: 7 CSV rows but hidden_states"},
        ErrorCase{"openvla", "nan", "task0--ep1--succ0.pkl", "hidden_states", "NaN at [2, 3, 4]"},
        ErrorCase{"openvla", "duplicate", "task0--ep1--succ1.pkl", "file name",
                  "duplicate episode id: task 0 episode 1"},
        ErrorCase{"openvla", "stats_differ", "task1--ep0--succ0.csv", "columns",
                  "sample statistics ['action/total_var', 'action/entropy_linkage.01'] differ"},
        ErrorCase{"openvla", "torch", "task0--ep0--succ1.pkl", "pickle",
                  "holds torch tensors but torch is not installed"},
        ErrorCase{"pi0", "dim_mismatch", "episode_002/inference_0000.npz", "hidden_states",
                  "embedding dimensions differ between episodes: D = 4 here but 8"},
        ErrorCase{"pi0", "no_label", "episode_001/meta.json", "success", "missing success label"},
        ErrorCase{"pi0", "length_mismatch", "episode_002/meta.json", "length",
                  "array lengths disagree"},
        ErrorCase{"pi0", "nan", "episode_001/inference_0001.pkl", "hidden_states",
                  "Inf at [2, 0, 0]"},
        ErrorCase{"pi0", "duplicate", "episode_002/meta.json", "episode_idx",
                  "duplicate episode id: task 1 episode 0"}),
    [](const auto& info) { return std::string(info.param.layout) + "_" + info.param.variant; });

TEST(ConverterTest, CsvOnlyCanBeAnError) {
  REQUIRE_PYTHON();
  TempDir tmp;
  MakeInputs(tmp, "openvla", tmp / "in");
  const RunResult r =
      ConvertLayout(tmp, "openvla", tmp / "in" + " " + tmp / "out --csv-only error");
  EXPECT_EQ(r.rc, 1);
  EXPECT_THAT(r.err,
              HasSubstr(tmp / "in/task3--ep0--succ1.csv: hidden_states: CSV without a pickle"));
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(ConverterTest, RefusesANonEmptyOutputFolder) {
  REQUIRE_PYTHON();
  TempDir tmp;
  MakeInputs(tmp, "openvla", tmp / "in");
  fs::create_directories(tmp / "out");
  std::ofstream(tmp / "out/keep.txt") << "mine";
  const RunResult r = ConvertLayout(tmp, "openvla", tmp / "in" + " " + tmp / "out");
  EXPECT_EQ(r.rc, 1);
  EXPECT_THAT(r.err, HasSubstr("folder exists and is not empty"));
  EXPECT_EQ(ReadText(tmp / "out/keep.txt"), "mine");
}

// --- pi0 layout ---

TEST(ConverterTest, Pi0AlignsPerExecutedStep) {
  REQUIRE_PYTHON();
  TempDir tmp;
  MakeInputs(tmp, "pi0", tmp / "in");
  for (const std::string pool : {"mean", "step"}) {
    const std::string out = tmp / ("out_" + pool);
    const RunResult r = ConvertLayout(tmp, "pi0", tmp / "in" + " " + out + " --pool " + pool);
    ASSERT_EQ(r.rc, 0) << r.err;
    const ReplayData data = LoadReplay(out);
    EXPECT_EQ(data.dataset.info.policy, "pi0");
    EXPECT_EQ(data.dataset.info.embed_dim, kPiD);
    EXPECT_EQ(data.dataset.info.action_dim, kPiA);
    ASSERT_EQ(data.episodes.size(), 3u);
    for (int e = 0; e < 3; ++e) {
      const Episode& ep = data.episodes[static_cast<size_t>(e)];
      const int M = kPi[e].inferences, T = kReplan * M - 2;
      EXPECT_EQ(ep.task, kPi[e].task);
      EXPECT_EQ(ep.success, kPi[e].success);
      ASSERT_EQ(ep.length, T);
      for (int t = 0; t < T; ++t) {
        const int i = t / kReplan, row = t % kReplan;
        for (int j = 0; j < kPiD; ++j) {
          // the final denoising step; mean over the H = 10 chunk rows of h / 4 is 1.125
          const float want = pool == "step" ? PiHidden(e, i, kPiS - 1, row, j)
                                            : PiHidden(e, i, kPiS - 1, 0, j) + 1.125f;
          ASSERT_EQ(ep.embeddings(t, j), want) << pool << " e" << e << " t" << t << " j" << j;
        }
        for (int a = 0; a < kPiA; ++a) ASSERT_EQ(ep.actions(t, a), PiChunk(e, i, row, a));
      }
      // the executed chunks, whole, as samples [M, 1, H, A] at steps 0, 5, 10, ...
      ASSERT_TRUE(ep.samples);
      ASSERT_EQ(ep.samples->shape, (std::vector<int64_t>{M, 1, kPiH, kPiA}));
      for (int i = 0; i < M; ++i) {
        EXPECT_EQ(ep.inference_steps[static_cast<size_t>(i)], kReplan * i);
        for (int h = 0; h < kPiH; ++h) {
          for (int a = 0; a < kPiA; ++a)
            ASSERT_EQ(ep.samples->at({i, 0, h, a}), PiChunk(e, i, h, a));
        }
      }
    }
    EXPECT_EQ(data.episodes[0].video, "videos/ep_000000.mp4");
    ExpectLoadersAgree(data);
  }
}

// --- a simulated-shaped dataset through numpy and back ---

Episode SimEpisode(int id, int d, int A) {
  Episode e;
  e.id = id;
  e.task = id % 2 == 0 ? 0 : 5;
  e.seed = id == 1 ? std::numeric_limits<uint64_t>::max() : 1000 + static_cast<uint64_t>(id);
  e.length = 5 + id;
  e.success = id % 3 == 0;
  if (!e.success) {
    e.onset_step = id % 2 == 0 ? std::optional<int>(2) : std::nullopt;
    e.failure_type = id % 2 == 0 ? core::FailureType::kDrop : core::FailureType::kOther;
  }
  auto ramp = [&](int rows, int cols, float off) {
    MatrixF m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) m(r, c) = off + 0.1f * static_cast<float>(r) - 1.3e-7f * c;
    }
    return m;
  };
  e.embeddings = ramp(e.length, d, static_cast<float>(id));
  e.actions = ramp(e.length, A, -static_cast<float>(id));
  if (id % 2 == 0) {
    e.layers = TensorF{{e.length, 3, d}, {}};
    e.layers->data.resize(static_cast<size_t>(e.layers->size()));
    for (size_t i = 0; i < e.layers->data.size(); ++i) e.layers->data[i] = std::sin(float(i));
    e.samples = TensorF{{2, 4, 3, A}, {}};
    e.samples->data.resize(static_cast<size_t>(e.samples->size()));
    for (size_t i = 0; i < e.samples->data.size(); ++i) e.samples->data[i] = std::cos(float(i));
    e.inference_steps = {0, 3};
  }
  e.token_prob = ramp(e.length, 7, 0.01f);
  e.token_entropy = ramp(e.length, 7, 3.0f);
  return e;
}

DatasetInfo SimInfo(int d, int A) {
  DatasetInfo info;
  info.suite = "libero10";
  info.policy = "scripted";
  info.embed_dim = d;
  info.action_dim = A;
  info.control_hz = 20;
  info.tasks = {{0, "pick", "pick up the cube"}, {5, "place", "place it in the bowl"}};
  info.provenance = {{"version", "abc"}, {"seeds", {1, 2, 3}}};
  return info;
}

TEST(ConverterTest, SimulatedDatasetRoundTripsThroughNumpy) {
  REQUIRE_PYTHON();
  TempDir tmp;
  {
    core::DatasetWriter w(tmp / "sim", SimInfo(6, 4));
    fs::create_directories(tmp / "sim/videos");
    std::ofstream(tmp / "sim/videos/ep_000002.mp4") << "video bytes";
    for (int id = 0; id < 6; ++id) {
      Episode e = SimEpisode(id, 6, 4);
      if (id == 2) e.video = core::DatasetWriter::VideoPath(2);
      w.Write(e);
    }
  }
  const RunResult r = ConvertLayout(tmp, "rewrite", tmp / "sim" + " " + tmp / "back");
  ASSERT_EQ(r.rc, 0) << r.err;
  const ReplayData a = LoadReplay(tmp / "sim"), b = LoadReplay(tmp / "back");
  EXPECT_EQ(core::InfoToJson(a.dataset.info), core::InfoToJson(b.dataset.info));
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(core::MetaToJson(a.dataset.metas[i]), core::MetaToJson(b.dataset.metas[i]));
    ExpectSameEpisode(a.episodes[i], b.episodes[i]);
  }
  EXPECT_EQ(ReadText(tmp / "back/videos/ep_000002.mp4"), "video bytes");
  ExpectLoadersAgree(b);
}

// --- validation of data in our schema (made by hand or by another tool) ---

class ReplayValidationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    core::DatasetWriter w(dir(), SimInfo(6, 4));
    for (int id = 0; id < 4; ++id) w.Write(SimEpisode(id, 6, 4));
  }
  std::string dir() const { return tmp_ / "ds"; }
  std::string file(const std::string& rel) const { return dir() + "/" + rel; }
  // the reading and the mapping loader fail alike
  std::string Load() {
    const std::string read = ErrorOf([&] { LoadReplay(dir()); });
    EXPECT_EQ(ErrorOf([&] { MapReplay(dir()); }), read);
    return read;
  }
  void EditManifest(const std::function<void(json&)>& edit) {
    json j = json::parse(ReadText(file("dataset.json")));
    edit(j);
    std::ofstream(file("dataset.json")) << j.dump(2);
  }
  void WriteF32(const std::string& rel, std::vector<int64_t> shape, float fill = 0.5f) {
    int64_t n = 1;
    for (auto s : shape) n *= s;
    std::vector<float> v(static_cast<size_t>(n), fill);
    core::WriteNpyF32(file(rel), shape, v.data());
  }
  TempDir tmp_;
};

TEST_F(ReplayValidationTest, LoadsAndAgreesWithCore) {
  const ReplayData data = LoadReplay(dir(), {.threads = 2});
  ASSERT_EQ(data.episodes.size(), 4u);
  ExpectLoadersAgree(data);
  EXPECT_EQ(data.Pointers().size(), 4u);
  EXPECT_EQ(data.Pointers()[2], &data.episodes[2]);
  uint64_t bytes = 0;
  for (const auto& m : data.dataset.metas) {
    for (const char* n : {"embeddings", "actions", "layers", "samples", "inference_steps",
                          "token_prob", "token_entropy"}) {
      const std::string p = file(m.dir + "/" + n + ".npy");
      if (fs::exists(p)) bytes += fs::file_size(p) - ReadNpyHeader(p).data_offset;
    }
  }
  EXPECT_EQ(data.ArrayBytes(), bytes);

  // the mapped view holds the same values
  MappedReplay mapped = MapReplay(dir(), {.threads = 2});
  ASSERT_EQ(mapped.episodes.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const Episode& e = data.episodes[i];
    const MappedEpisode& m = mapped.episodes[i];
    EXPECT_EQ(m.meta.id, e.id);
    EXPECT_TRUE(m.embeddings.Matrix() == e.embeddings);
    EXPECT_TRUE(m.actions.Matrix() == e.actions);
    ASSERT_EQ(m.layers.has_value(), e.layers.has_value());
    if (e.layers) {
      EXPECT_EQ(m.layers->shape(), e.layers->shape);
      EXPECT_TRUE(std::equal(e.layers->data.begin(), e.layers->data.end(), m.layers->f32()));
      EXPECT_TRUE(
          std::equal(e.inference_steps.begin(), e.inference_steps.end(), m.inference_steps->i32()));
    }
    ASSERT_TRUE(m.token_entropy);
    EXPECT_TRUE(m.token_entropy->Matrix() == *e.token_entropy);
  }
  MappedReplay moved = std::move(mapped);
  EXPECT_TRUE(moved.episodes[3].embeddings.Matrix() == data.episodes[3].embeddings);
}

TEST_F(ReplayValidationTest, EmbeddingDimensionsThatDiffer) {
  WriteF32("ep_000002/embeddings.npy", {7, 5});
  EXPECT_THAT(Load(), AllOf(HasSubstr(file("ep_000002/embeddings.npy") + ": shape: [7, 5]"),
                            HasSubstr("embedding dimensions differ between episodes: this one "
                                      "has d = 5, the dataset's embed_dim is 6")));
}

TEST_F(ReplayValidationTest, MissingSuccessLabel) {
  EditManifest([](json& j) { j["episodes"][1].erase("success"); });
  EXPECT_THAT(Load(), HasSubstr("dataset.json: episodes[1].success: missing field"));
}

TEST_F(ReplayValidationTest, ArrayLengthsThatDisagree) {
  WriteF32("ep_000001/actions.npy", {5, 4});
  EXPECT_THAT(Load(), AllOf(HasSubstr(file("ep_000001/actions.npy") + ": shape: [5, 4]"),
                            HasSubstr("array lengths disagree: 5 action rows for an episode of "
                                      "length 6")));
}

TEST_F(ReplayValidationTest, InferenceStepsThatDisagreeWithSamples) {
  std::vector<int32_t> steps = {0, 1, 2};
  core::WriteNpyI32(file("ep_000000/inference_steps.npy"), {3}, steps.data());
  EXPECT_THAT(Load(), AllOf(HasSubstr(file("ep_000000/inference_steps.npy") + ": shape: [3]"),
                            HasSubstr("array lengths disagree")));
}

TEST_F(ReplayValidationTest, NonFiniteValues) {
  const Episode e = SimEpisode(3, 6, 4);
  MatrixF emb = e.embeddings;
  emb(4, 2) = std::numeric_limits<float>::quiet_NaN();
  core::WriteNpyF32(file("ep_000003/embeddings.npy"), {emb.rows(), emb.cols()}, emb.data());
  EXPECT_THAT(Load(), HasSubstr(file("ep_000003/embeddings.npy") +
                                ": values: NaN at [4, 2] (flat index 26"));
  emb(4, 2) = std::numeric_limits<float>::infinity();
  core::WriteNpyF32(file("ep_000003/embeddings.npy"), {emb.rows(), emb.cols()}, emb.data());
  EXPECT_THAT(Load(), HasSubstr(": values: Inf at [4, 2]"));
}

TEST_F(ReplayValidationTest, DuplicateIds) {
  EditManifest([](json& j) { j["episodes"][2]["id"] = 1; });
  EXPECT_THAT(Load(), HasSubstr("dataset.json: episodes[2].id: duplicate episode id 1"));
}

TEST_F(ReplayValidationTest, LayerCountsThatDiffer) {
  WriteF32("ep_000002/layers.npy", {7, 2, 6});
  EXPECT_THAT(Load(), AllOf(HasSubstr(file("ep_000002/layers.npy") + ": shape: L (layers) = 2"),
                            HasSubstr(file("ep_000000/layers.npy") + " has L (layers) = 3")));
}

TEST_F(ReplayValidationTest, BrokenFiles) {
  const std::string p = file("ep_000001/embeddings.npy");
  fs::resize_file(p, fs::file_size(p) - 4);
  EXPECT_THAT(Load(), HasSubstr(p + ": truncated: data has"));
  std::ofstream(p) << "not npy";
  EXPECT_THAT(Load(), HasSubstr(p + ": bad magic"));
  fs::remove(p);
  EXPECT_THAT(Load(), HasSubstr(p + ": missing file (required)"));
  std::vector<int32_t> ints(6 * 6, 1);
  core::WriteNpyI32(p, {6, 6}, ints.data());
  EXPECT_THAT(Load(), HasSubstr(p + ": dtype: expected float32"));
}

TEST_F(ReplayValidationTest, InferenceStepsOutOfRange) {
  std::vector<int32_t> steps = {0, 99};
  core::WriteNpyI32(file("ep_000002/inference_steps.npy"), {2}, steps.data());
  EXPECT_THAT(Load(), HasSubstr(file("ep_000002/inference_steps.npy") +
                                ": values: inference_steps[1] = 99 is outside [0, T) = [0, 7)"));
}

TEST_F(ReplayValidationTest, ErrorOfTheLowestEpisodeWins) {
  WriteF32("ep_000003/actions.npy", {1, 4});
  WriteF32("ep_000001/actions.npy", {1, 4});
  for (int threads : {1, 2, 4}) {
    EXPECT_THAT(ErrorOf([&] { LoadReplay(dir(), {.threads = threads}); }),
                HasSubstr("ep_000001/actions.npy"));
  }
}

// --- the split the protocol can make ---

Dataset TaskDataset(int tasks, bool with_failure = true) {
  Dataset ds;
  ds.dir = "/data/real";
  for (int t = 0; t < tasks; ++t) ds.info.tasks.push_back({t, "t", "i"});
  int id = 0;
  for (int t = 0; t < tasks; ++t) {
    for (int k = 0; k < 3; ++k) {
      core::EpisodeMeta m;
      m.id = id++;
      m.task = t;
      m.success = !with_failure || k != 0;
      ds.metas.push_back(m);
    }
  }
  return ds;
}

TEST(SplitTest, TenTasksUseThePaperSplit) {
  const SplitSpec s = ResolveSplit(TaskDataset(10), std::nullopt);
  EXPECT_EQ(s.seen, 7);
  EXPECT_EQ(s.unseen, 3);
}

TEST(SplitTest, FewerTasksNeedExplicitCounts) {
  const std::string msg = ErrorOf([] { ResolveSplit(TaskDataset(4), std::nullopt); });
  EXPECT_THAT(msg, AllOf(HasSubstr("/data/real/dataset.json: tasks: "),
                         HasSubstr("7 seen + 3 unseen of 10 tasks"),
                         HasSubstr("4 tasks with episodes (ids 0, 1, 2, 3)"),
                         HasSubstr("seen + unseen <= 4, e.g. seen 3, unseen 1")));
  const SplitSpec s = ResolveSplit(TaskDataset(4), SplitSpec{3, 1});
  EXPECT_EQ(s.seen, 3);
  EXPECT_EQ(s.unseen, 1);
}

TEST(SplitTest, CountsThatDoNotFit) {
  EXPECT_THAT(ErrorOf([] {
                ResolveSplit(TaskDataset(4), SplitSpec{4, 1});
              }),
              HasSubstr("cannot split 4 tasks with episodes (ids 0, 1, 2, 3) into 4 seen + 1 "
                        "unseen: need seen >= 1, unseen >= 1 and seen + unseen <= 4"));
  EXPECT_THAT(ErrorOf([] {
                ResolveSplit(TaskDataset(4), SplitSpec{3, 0});
              }),
              HasSubstr("need seen >= 1, unseen >= 1"));
  EXPECT_THAT(ErrorOf([] {
                ResolveSplit(TaskDataset(1), SplitSpec{1, 1});
              }),
              HasSubstr("needs at least 2 tasks"));
}

TEST(SplitTest, TasksWithoutEpisodesDoNotCount) {
  Dataset ds = TaskDataset(10);
  ds.info.tasks.push_back({42, "empty", ""});
  EXPECT_EQ(TasksWithEpisodes(ds).size(), 10u);
  EXPECT_EQ(ResolveSplit(ds, std::nullopt).seen, 7);
}

TEST(SplitTest, BothLabelsAreNeeded) {
  EXPECT_THAT(ErrorOf([] { ResolveSplit(TaskDataset(10, false), std::nullopt); }),
              HasSubstr("30 successes and 0 failures"));
}

}  // namespace
}  // namespace fdb::policies
