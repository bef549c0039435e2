#include "core/dataset.h"
#include "core/dir_lock.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "core/error.h"
#include "core/npy.h"
#include "core/thread_pool.h"
#include "tests/core/test_util.h"

namespace fdb::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::AllOf;
using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::TempDir;

constexpr int kD = 4, kA = 3;

DatasetInfo MakeInfo() {
  DatasetInfo info;
  info.suite = "unit";
  info.policy = "scripted";
  info.embed_dim = kD;
  info.action_dim = kA;
  info.control_hz = 20;
  info.tasks = {{0, "pick", "pick up the cube"}, {5, "place", "place the cube in the bowl"}};
  info.provenance = {{"version", "abc123"}, {"seed", 7}};
  return info;
}

MatrixF Ramp(int rows, int cols, float offset) {
  MatrixF m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) m(r, c) = offset + 0.5f * r - 0.25f * c;
  }
  return m;
}

TensorF RampTensor(std::vector<int64_t> shape, float offset) {
  TensorF t;
  t.shape = std::move(shape);
  t.data.resize(static_cast<size_t>(t.size()));
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = offset + 0.125f * static_cast<float>(i);
  return t;
}

// ep 0: success with every optional array; ep 1: failure with onset; ep 2: failure, tokens only
Episode MakeEpisode(int id) {
  Episode e;
  e.id = id;
  e.seed = 1000 + static_cast<uint64_t>(id);
  const int kind = id % 3;
  e.task = kind == 2 ? 5 : 0;
  e.length = 6 + kind;
  e.success = kind == 0;
  if (kind == 1) {
    e.onset_step = 3;
    e.failure_type = FailureType::kDrop;
  } else if (kind == 2) {
    e.failure_type = FailureType::kOther;
  }
  e.embeddings = Ramp(e.length, kD, static_cast<float>(id));
  e.actions = Ramp(e.length, kA, -static_cast<float>(id));
  if (kind == 0) {
    e.layers = RampTensor({e.length, 2, kD}, 1.0f);
    e.samples = RampTensor({3, 5, 1, kA}, -2.0f);
    e.inference_steps = {0, 2, 5};
  }
  if (kind != 1) {
    e.token_prob = Ramp(e.length, 7, 0.1f);
    e.token_entropy = Ramp(e.length, 7, 2.0f);
  }
  return e;
}

void ExpectSameEpisode(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.onset_step, b.onset_step);
  EXPECT_EQ(a.failure_type, b.failure_type);
  EXPECT_EQ(a.video, b.video);
  EXPECT_EQ(a.embeddings, b.embeddings);
  EXPECT_EQ(a.actions, b.actions);
  ASSERT_EQ(a.layers.has_value(), b.layers.has_value());
  if (a.layers) {
    EXPECT_EQ(a.layers->shape, b.layers->shape);
    EXPECT_EQ(a.layers->data, b.layers->data);
  }
  ASSERT_EQ(a.samples.has_value(), b.samples.has_value());
  if (a.samples) {
    EXPECT_EQ(a.samples->shape, b.samples->shape);
    EXPECT_EQ(a.samples->data, b.samples->data);
  }
  EXPECT_EQ(a.inference_steps, b.inference_steps);
  ASSERT_EQ(a.token_prob.has_value(), b.token_prob.has_value());
  if (a.token_prob) {
    EXPECT_EQ(*a.token_prob, *b.token_prob);
    EXPECT_EQ(*a.token_entropy, *b.token_entropy);
  }
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void WriteDataset(const std::string& dir, int n) {
  DatasetWriter w(dir, MakeInfo());
  for (int i = 0; i < n; ++i) w.Write(MakeEpisode(i));
}

// --- writing and reading back ---

TEST(Dataset, RoundTripsEveryFieldAndArray) {
  TempDir tmp;
  const std::string dir = tmp / "ds";
  {
    DatasetWriter w(dir, MakeInfo());
    // written out of order: the manifest is kept sorted by id
    for (int id : {2, 0, 1}) w.Write(MakeEpisode(id));
    EXPECT_TRUE(w.Has(1));
    EXPECT_FALSE(w.Has(3));
    ASSERT_EQ(w.episodes().size(), 3u);
    EXPECT_EQ(w.episodes()[0].id, 0);
  }
  EXPECT_EQ(Entries(dir), (std::vector<std::string>{".lock", "dataset.json", "ep_000000",
                                                    "ep_000001", "ep_000002"}));
  EXPECT_EQ(Entries(dir + "/ep_000000"),
            (std::vector<std::string>{"actions.npy", "embeddings.npy", "inference_steps.npy",
                                      "layers.npy", "samples.npy", "token_entropy.npy",
                                      "token_prob.npy"}));
  EXPECT_EQ(Entries(dir + "/ep_000001"),
            (std::vector<std::string>{"actions.npy", "embeddings.npy"}));

  const Dataset ds = OpenDataset(dir);
  EXPECT_EQ(ds.info.suite, "unit");
  EXPECT_EQ(ds.info.policy, "scripted");
  EXPECT_EQ(ds.info.embed_dim, kD);
  EXPECT_EQ(ds.info.action_dim, kA);
  EXPECT_EQ(ds.info.control_hz, 20);
  ASSERT_EQ(ds.info.tasks.size(), 2u);
  EXPECT_EQ(ds.info.tasks[1].id, 5);
  EXPECT_EQ(ds.info.tasks[1].instruction, "place the cube in the bowl");
  EXPECT_EQ(ds.info.provenance, MakeInfo().provenance);
  ASSERT_EQ(ds.metas.size(), 3u);
  EXPECT_EQ(ds.metas[1].dir, "ep_000001");
  EXPECT_EQ(ds.metas[1].onset_step, 3);
  EXPECT_EQ(ds.metas[1].failure_type, FailureType::kDrop);
  EXPECT_TRUE(ds.metas[0].has_layers && ds.metas[0].has_samples && ds.metas[0].has_tokens);
  EXPECT_TRUE(!ds.metas[2].has_layers && !ds.metas[2].has_samples && ds.metas[2].has_tokens);

  const std::vector<Episode> eps = LoadAllEpisodes(ds);
  ASSERT_EQ(eps.size(), 3u);
  for (int i = 0; i < 3; ++i) ExpectSameEpisode(eps[static_cast<size_t>(i)], MakeEpisode(i));
}

TEST(Dataset, SampleStatsRoundTripAndBadOnesFailNamingTheField) {
  TempDir tmp;
  const std::string dir = tmp / "ds";
  DatasetInfo info = MakeInfo();
  info.sample_stat_names = {"action/total_var", "action/entropy_linkage.05"};
  Episode with = MakeEpisode(1);
  with.sample_stats = Episode::SampleStats{info.sample_stat_names, Ramp(with.length, 2, 0.75f)};
  {
    DatasetWriter w(dir, info);
    w.Write(with);
    w.Write(MakeEpisode(0));  // no statistics
    Episode bad = MakeEpisode(3);
    bad.sample_stats = Episode::SampleStats{{"action/total_var", "other"}, Ramp(bad.length, 2, 0.f)};
    EXPECT_THAT(ErrorOf([&] { w.Write(bad); }), HasSubstr("episode 3: sample_stats: column names differ"));
    bad.sample_stats = Episode::SampleStats{info.sample_stat_names, Ramp(bad.length, 3, 0.f)};
    EXPECT_THAT(ErrorOf([&] { w.Write(bad); }), HasSubstr("episode 3: sample_stats: shape"));
    bad.sample_stats = Episode::SampleStats{info.sample_stat_names, Ramp(bad.length, 2, 0.f)};
    bad.sample_stats->values(2, 1) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THAT(ErrorOf([&] { w.Write(bad); }), HasSubstr("episode 3: sample_stats: NaN"));
  }
  const Dataset ds = OpenDataset(dir);
  EXPECT_EQ(ds.info.sample_stat_names, info.sample_stat_names);
  ASSERT_EQ(ds.metas.size(), 2u);
  EXPECT_FALSE(ds.metas[0].has_sample_stats);
  EXPECT_TRUE(ds.metas[1].has_sample_stats);
  const Episode back = LoadEpisode(ds, ds.metas[1]);
  ASSERT_TRUE(back.sample_stats);
  EXPECT_EQ(back.sample_stats->names, info.sample_stat_names);
  EXPECT_EQ(back.sample_stats->values, with.sample_stats->values);
  EXPECT_EQ(back.sample_stats->Column("action/entropy_linkage.05"), 1);
  EXPECT_EQ(back.sample_stats->Column("action/entropy_linkage.01"), -1);
  EXPECT_FALSE(LoadEpisode(ds, ds.metas[0]).sample_stats);
  // the keys are written only where they say something (datasets without them are unchanged)
  const json j = json::parse(testing::ReadBytes(tmp / "ds/dataset.json"));
  EXPECT_FALSE(j["episodes"][0].contains("has_sample_stats"));
  EXPECT_EQ(j["episodes"][1]["has_sample_stats"], true);
  EXPECT_FALSE(InfoToJson(MakeInfo()).contains("sample_stat_names"));
  // a missing array, a manifest without names, duplicate names
  fs::remove(dir + "/ep_000001/sample_stats.npy");
  EXPECT_THAT(ErrorOf([&] { LoadEpisode(ds, ds.metas[1]); }), HasSubstr("sample_stats.npy"));
  auto open_with = [&](const json& manifest) {
    std::ofstream(dir + "/dataset.json") << manifest.dump(2);
    return ErrorOf([&] { OpenDataset(dir); });
  };
  json m = j;
  m.erase("sample_stat_names");
  EXPECT_THAT(open_with(m),
              HasSubstr("dataset.json: episodes[1].has_sample_stats: is true but the dataset lists no sample_stat_names"));
  m = j;
  m["sample_stat_names"] = {"a", "a"};
  EXPECT_THAT(open_with(m), HasSubstr("sample_stat_names: duplicate name 'a'"));
}

// demonstrations for behaviour cloning: camera images (uint8), proprioception, instruction
Episode WithImages(int id, int views, int side) {
  Episode e = MakeEpisode(id);
  ImagesU8 im;
  im.shape = {e.length, views, side, side, 3};
  im.data.resize(static_cast<size_t>(im.size()));
  for (size_t i = 0; i < im.data.size(); ++i) im.data[i] = static_cast<uint8_t>((i * 37 + id) % 256);
  e.images = std::move(im);
  e.proprio = Ramp(e.length, 10, 0.5f);
  e.instruction = "put the " + std::to_string(id) + " cube in the bowl";
  return e;
}

DatasetInfo CameraInfo() {
  DatasetInfo info = MakeInfo();
  info.cameras = {"agentview", "eye_in_hand"};
  return info;
}

TEST(Dataset, ImagesProprioAndInstructionRoundTrip) {
  TempDir tmp;
  const std::string dir = tmp / "ds";
  const Episode with = WithImages(0, 2, 4);
  {
    DatasetWriter w(dir, CameraInfo());
    w.Write(with);
    w.Write(MakeEpisode(1));  // none of them: the optional keys stay out
  }
  EXPECT_EQ(Entries(dir + "/ep_000000"),
            (std::vector<std::string>{"actions.npy", "embeddings.npy", "images.npy",
                                      "inference_steps.npy", "layers.npy", "proprio.npy",
                                      "samples.npy", "token_entropy.npy", "token_prob.npy"}));
  EXPECT_THAT(testing::ReadBytes(dir + "/ep_000000/images.npy"), HasSubstr("'descr': '|u1'"));
  const json j = json::parse(testing::ReadBytes(dir + "/dataset.json"));
  EXPECT_EQ(j["cameras"], (json{"agentview", "eye_in_hand"}));
  EXPECT_EQ(j["episodes"][0]["instruction"], with.instruction);
  EXPECT_EQ(j["episodes"][0]["has_images"], true);
  EXPECT_EQ(j["episodes"][0]["has_proprio"], true);
  for (const char* key : {"instruction", "has_images", "has_proprio"}) {
    EXPECT_FALSE(j["episodes"][1].contains(key)) << key;
  }
  EXPECT_FALSE(InfoToJson(MakeInfo()).contains("cameras"));

  const Dataset ds = OpenDataset(dir);
  EXPECT_EQ(ds.info.cameras, CameraInfo().cameras);
  const Episode back = LoadEpisode(ds, ds.metas[0]);
  ExpectSameEpisode(back, with);
  EXPECT_EQ(back.instruction, with.instruction);
  ASSERT_TRUE(back.images && back.proprio);
  EXPECT_EQ(back.images->shape, (std::vector<int64_t>{6, 2, 4, 4, 3}));
  EXPECT_EQ(back.images->data, with.images->data);
  EXPECT_EQ(*back.proprio, *with.proprio);
  const Episode plain = LoadEpisode(ds, ds.metas[1]);
  EXPECT_FALSE(plain.images || plain.proprio);
  EXPECT_TRUE(plain.instruction.empty());
  // a resumed writer must agree on the cameras
  DatasetInfo other = CameraInfo();
  other.cameras = {"agentview"};
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(dir, other); }),
              AllOf(HasSubstr("dataset.json"), HasSubstr("cameras")));
}

TEST(Dataset, BadImagesAndProprioAreRejectedNamingTheField) {
  TempDir tmp;
  const std::string dir = tmp / "ds";
  {
    DatasetWriter w(dir, CameraInfo());
    auto write_error = [&](const Episode& e) { return ErrorOf([&] { w.Write(e); }); };
    Episode e = WithImages(3, 2, 4);
    e.images->shape = {e.length, 2, 4, 5, 3};  // not square
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: images: shape"));
    e.images->shape = {e.length, 1, 4, 4, 3};  // one camera of two
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: images: shape"));
    e.images->shape = {e.length + 1, 2, 4, 4, 3};
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: images: shape"));
    e = WithImages(3, 2, 4);
    e.images->data.pop_back();
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: images: data has"));
    e = WithImages(3, 2, 4);
    (*e.proprio)(1, 4) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: proprio: NaN"));
    e = WithImages(3, 2, 4);
    e.proprio = Ramp(e.length - 1, 10, 0.f);
    EXPECT_THAT(write_error(e), HasSubstr("episode 3: proprio: shape"));
    EXPECT_FALSE(w.Has(3));
    w.Write(WithImages(0, 2, 4));
  }
  {
    DatasetWriter w(tmp / "no_cameras", MakeInfo());
    EXPECT_THAT(ErrorOf([&] { w.Write(WithImages(0, 2, 4)); }),
                HasSubstr("images: given but the dataset lists no cameras"));
  }
  const Dataset ds = OpenDataset(dir);
  auto load_error = [&] { return ErrorOf([&] { LoadEpisode(ds, ds.metas[0]); }); };
  const std::string images = dir + "/ep_000000/images.npy", proprio = dir + "/ep_000000/proprio.npy";
  const std::string good_images = testing::ReadBytes(images);
  // float32 pixels
  const std::vector<float> fpix(6 * 2 * 4 * 4 * 3, 0.5f);
  WriteNpyF32(images, {6, 2, 4, 4, 3}, fpix.data());
  EXPECT_THAT(load_error(), AllOf(HasSubstr("images.npy"), HasSubstr("dtype"), HasSubstr("uint8")));
  // the wrong size: not square, the wrong camera count, 4 channels, the wrong length, rank 4
  const std::vector<uint8_t> pix(6 * 2 * 5 * 5 * 4, 1);
  for (const std::vector<int64_t>& shape : std::vector<std::vector<int64_t>>{
           {6, 2, 4, 5, 3}, {6, 1, 4, 4, 3}, {6, 2, 4, 4, 4}, {5, 2, 4, 4, 3}}) {
    WriteNpyU8(images, shape, pix.data());
    EXPECT_THAT(load_error(), AllOf(HasSubstr("images.npy"), HasSubstr("shape"))) << shape[1];
  }
  WriteNpyU8(images, {6, 2, 4, 12}, pix.data());
  EXPECT_THAT(load_error(), AllOf(HasSubstr("images.npy"), HasSubstr("rank 5")));
  testing::WriteBytes(images, good_images);
  EXPECT_NO_THROW(LoadEpisode(ds, ds.metas[0]));
  // NaN proprioception
  MatrixF bad = Ramp(6, 10, 0.f);
  bad(2, 3) = std::numeric_limits<float>::quiet_NaN();
  WriteNpyF32(proprio, {6, 10}, bad.data());
  EXPECT_THAT(load_error(), AllOf(HasSubstr("proprio.npy"), HasSubstr("NaN")));
  fs::remove(proprio);
  EXPECT_THAT(load_error(), AllOf(HasSubstr("proprio.npy"), HasSubstr("missing")));
  // a manifest that lists images without cameras
  json m = json::parse(testing::ReadBytes(dir + "/dataset.json"));
  m.erase("cameras");
  testing::WriteBytes(dir + "/dataset.json", m.dump(2));
  EXPECT_THAT(ErrorOf([&] { OpenDataset(dir); }),
              HasSubstr("episodes[0].has_images: is true but the dataset lists no cameras"));
  m["cameras"] = {"agentview", "agentview"};
  testing::WriteBytes(dir + "/dataset.json", m.dump(2));
  EXPECT_THAT(ErrorOf([&] { OpenDataset(dir); }), HasSubstr("cameras: duplicate camera"));
}

TEST(Dataset, ManifestJsonLayout) {
  TempDir tmp;
  WriteDataset(tmp.path(), 2);
  const json j = json::parse(testing::ReadBytes(tmp / "dataset.json"));
  EXPECT_EQ(j["schema_version"], kSchemaVersion);
  EXPECT_EQ(j["tasks"][0],
            (json{{"id", 0}, {"name", "pick"}, {"instruction", "pick up the cube"}}));
  const json& e = j["episodes"][1];
  EXPECT_EQ(e, (json{{"id", 1},
                     {"task", 0},
                     {"seed", 1001},
                     {"success", false},
                     {"length", 7},
                     {"onset_step", 3},
                     {"failure_type", "drop"},
                     {"video", ""},
                     {"has_layers", false},
                     {"has_samples", false},
                     {"has_tokens", false},
                     {"dir", "ep_000001"}}));
  EXPECT_TRUE(j["episodes"][0]["onset_step"].is_null());
  EXPECT_EQ(MetaToJson(OpenDataset(tmp.path()).metas[1]), e);
}

TEST(Dataset, Uint64SeedsSurviveAsUnsignedJson) {
  TempDir tmp;
  Episode e = MakeEpisode(1);
  e.seed = std::numeric_limits<uint64_t>::max();
  {
    DatasetWriter w(tmp.path(), MakeInfo());
    w.Write(e);
  }
  EXPECT_THAT(testing::ReadBytes(tmp / "dataset.json"), HasSubstr("18446744073709551615"));
  const Dataset ds = OpenDataset(tmp.path());
  EXPECT_EQ(ds.metas[0].seed, std::numeric_limits<uint64_t>::max());
}

TEST(Dataset, EmptyAndZeroLengthEpisodes) {
  TempDir tmp;
  {
    DatasetWriter w(tmp.path(), MakeInfo());
    Episode e;
    e.id = 9;
    e.length = 0;
    e.embeddings = MatrixF(0, kD);
    e.actions = MatrixF(0, kA);
    e.samples = RampTensor({0, 4, 1, kA}, 0);
    w.Write(e);
  }
  const Dataset ds = OpenDataset(tmp.path());
  ASSERT_EQ(ds.metas.size(), 1u);
  const Episode e = LoadEpisode(ds, ds.metas[0]);
  EXPECT_EQ(e.embeddings.rows(), 0);
  EXPECT_EQ(e.embeddings.cols(), kD);
  EXPECT_EQ(e.samples->shape, (std::vector<int64_t>{0, 4, 1, kA}));
}

TEST(Dataset, VideoPathMustExistWhenGiven) {
  TempDir tmp;
  DatasetWriter w(tmp.path(), MakeInfo());
  Episode e = MakeEpisode(4);
  e.video = DatasetWriter::VideoPath(4);
  EXPECT_EQ(e.video, "videos/ep_000004.mp4");
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), AllOf(HasSubstr("video"), HasSubstr("ep_000004.mp4")));
  fs::create_directories(tmp / "videos");
  testing::WriteBytes(tmp / e.video, "fake mp4");
  w.Write(e);
  EXPECT_EQ(OpenDataset(tmp.path()).metas[0].video, "videos/ep_000004.mp4");
}

TEST(Dataset, WriterRejectsBadEpisodes) {
  TempDir tmp;
  DatasetWriter w(tmp.path(), MakeInfo());
  w.Write(MakeEpisode(0));
  EXPECT_THAT(ErrorOf([&] { w.Write(MakeEpisode(0)); }), HasSubstr("duplicate episode id"));

  Episode e = MakeEpisode(1);
  e.embeddings = Ramp(e.length, kD + 1, 0);
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), AllOf(HasSubstr("episode 1"), HasSubstr("embeddings")));
  e = MakeEpisode(1);
  e.actions(2, 1) = std::nanf("");
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), AllOf(HasSubstr("actions"), HasSubstr("NaN")));
  e = MakeEpisode(1);
  e.onset_step = e.length;
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), HasSubstr("onset_step"));
  e = MakeEpisode(0);
  e.id = 3;
  e.onset_step = 1;
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), AllOf(HasSubstr("onset_step"), HasSubstr("success")));
  e = MakeEpisode(1);
  e.task = 42;
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), HasSubstr("task"));
  e = MakeEpisode(3);
  e.inference_steps = {0, 1};
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), HasSubstr("inference_steps"));
  e = MakeEpisode(3);
  e.token_entropy.reset();
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), HasSubstr("token_entropy"));
  e = MakeEpisode(3);
  e.layers = RampTensor({e.length, 2, kD - 1}, 0);
  EXPECT_THAT(ErrorOf([&] { w.Write(e); }), HasSubstr("layers"));

  // nothing partial was left behind and the manifest still lists only episode 0
  EXPECT_EQ(Entries(tmp.path()), (std::vector<std::string>{".lock", "dataset.json", "ep_000000"}));
  EXPECT_EQ(OpenDataset(tmp.path()).metas.size(), 1u);
}

TEST(Dataset, WriteIsThreadSafe) {
  TempDir tmp;
  {
    DatasetWriter w(tmp.path(), MakeInfo());
    ThreadPool pool(4);
    pool.ParallelFor(24, [&](size_t i, int) { w.Write(MakeEpisode(static_cast<int>(i))); });
    EXPECT_EQ(w.episodes().size(), 24u);
  }
  const Dataset ds = OpenDataset(tmp.path());
  ASSERT_EQ(ds.metas.size(), 24u);
  for (int i = 0; i < 24; ++i) {
    EXPECT_EQ(ds.metas[static_cast<size_t>(i)].id, i);
    ExpectSameEpisode(LoadEpisode(ds, ds.metas[static_cast<size_t>(i)]), MakeEpisode(i));
  }
}

TEST(Dataset, OneWriterPerFolder) {
  TempDir tmp;
  DatasetWriter w(tmp.path(), MakeInfo());
  const std::string err = ErrorOf([&] { DatasetWriter second(tmp.path(), MakeInfo()); });
  EXPECT_THAT(err, HasSubstr("another fdbench process (pid " + std::to_string(::getpid()) + ")"));
  EXPECT_THAT(err, HasSubstr("dataset folder"));
}

// a lock left by a killed process is taken over: the kernel dropped its flock with the process
TEST(Dataset, LockOfAKilledProcessIsTakenOver) {
  TempDir tmp;
  const std::string lock_path = tmp.path() + "/.lock";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // raw system calls only after fork: take the lock as AcquireDirLock does
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) ::_exit(1);
    char pid[32];
    const int n = std::snprintf(pid, sizeof(pid), "%d\n", int(::getpid()));
    if (::ftruncate(fd, 0) != 0 || ::write(fd, pid, size_t(n)) != n) ::_exit(1);
    ::pause();  // killed below while holding it
    ::_exit(0);
  }
  // wait until the child holds the lock (its pid is in the file), then kill it
  const std::string lock = tmp.path() + "/.lock";
  for (int i = 0; i < 500 && testing::ReadBytes(lock).find(std::to_string(child)) == std::string::npos; ++i)
    ::usleep(10000);
  ASSERT_NE(testing::ReadBytes(lock).find(std::to_string(child)), std::string::npos);
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(tmp.path(), MakeInfo()); }), HasSubstr(std::to_string(child)));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  DatasetWriter w(tmp.path(), MakeInfo());  // taken over
  EXPECT_EQ(testing::ReadBytes(lock), std::to_string(::getpid()) + "\n");
}

// docs/rollout-format.md's numpy snippet runs on a dataset we wrote (docs must not drift)
TEST(RolloutFormatDoc, NumpySnippetLoadsADataset) {
  const std::string py = testing::PythonWithNumpy();
  if (py.empty()) GTEST_SKIP() << "python3 with numpy not found; the docs snippet is not tested";
  const std::string doc =
      testing::ReadBytes(std::string(FDB_SOURCE_DIR) + "/docs/rollout-format.md");
  const std::string open = "```python\n";
  const size_t begin = doc.find(open);
  ASSERT_NE(begin, std::string::npos) << "no python snippet in docs/rollout-format.md";
  const size_t end = doc.find("```", begin + open.size());
  ASSERT_NE(end, std::string::npos);
  std::string snippet = doc.substr(begin + open.size(), end - begin - open.size());
  TempDir tmp;
  WriteDataset(tmp / "ds", 3);
  const std::string placeholder = "\"path/to/dataset\"";
  ASSERT_NE(snippet.find(placeholder), std::string::npos);
  snippet.replace(snippet.find(placeholder), placeholder.size(), "\"" + (tmp / "ds") + "\"");
  testing::WriteBytes(tmp / "snippet.py", snippet);
  const std::string cmd = py + " " + (tmp / "snippet.py") + " > " + (tmp / "out.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::ReadBytes(tmp / "out.txt");
  EXPECT_EQ(testing::ReadBytes(tmp / "out.txt"),
            "0 True None (6, 4)\n1 False 3 (7, 4)\n2 False None (8, 4)\n");
}

// --- crash safety and resume ---

// leaves the folder as a run killed at the worst moments would: a half-written temporary
// episode, a complete episode renamed into place but never listed, a half-written manifest.tmp
void SimulateKill(const std::string& dir) {
  const std::string partial = dir + "/.tmp_ep_000002_deadbeef";
  fs::create_directories(partial);
  const std::string emb = EncodeNpy(NpyDtype::kFloat32, {6, kD}, MakeEpisode(0).embeddings.data());
  testing::WriteBytes(partial + "/embeddings.npy", emb.substr(0, emb.size() / 2));
  fs::copy(dir + "/ep_000001", dir + "/ep_000003");
  testing::WriteBytes(dir + "/dataset.json.tmp", "{\"schema_version\": 1, \"epis");
}

TEST(CrashSafety, ReaderSeesOnlyCompleteListedEpisodes) {
  TempDir tmp;
  WriteDataset(tmp.path(), 2);
  SimulateKill(tmp.path());
  const Dataset ds = OpenDataset(tmp.path());
  ASSERT_EQ(ds.metas.size(), 2u);
  EXPECT_EQ(ds.metas[0].id, 0);
  EXPECT_EQ(ds.metas[1].id, 1);
  const auto eps = LoadAllEpisodes(ds);
  ExpectSameEpisode(eps[1], MakeEpisode(1));
}

TEST(CrashSafety, ResumedWriterCleansUpAndContinues) {
  TempDir tmp;
  WriteDataset(tmp.path(), 2);
  SimulateKill(tmp.path());
  {
    DatasetWriter w(tmp.path(), MakeInfo());
    EXPECT_EQ(w.episodes().size(), 2u);
    EXPECT_TRUE(w.Has(0));
    EXPECT_TRUE(w.Has(1));
    EXPECT_FALSE(w.Has(2));
    EXPECT_FALSE(w.Has(3));
    // stale temporaries and the unlisted episode are gone
    EXPECT_EQ(Entries(tmp.path()),
              (std::vector<std::string>{".lock", "dataset.json", "ep_000000", "ep_000001"}));
    for (int id = 0; id < 5; ++id) {
      if (!w.Has(id)) w.Write(MakeEpisode(id));
    }
  }
  const Dataset ds = OpenDataset(tmp.path());
  ASSERT_EQ(ds.metas.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    ExpectSameEpisode(LoadEpisode(ds, ds.metas[static_cast<size_t>(i)]), MakeEpisode(i));
  }
}

TEST(CrashSafety, WriteOverAnUnlistedFolderReplacesIt) {
  TempDir tmp;
  DatasetWriter w(tmp.path(), MakeInfo());
  // an unlisted folder appearing after the writer opened (as a kill between rename and
  // manifest would leave for the next run) must not block the write
  fs::create_directories(tmp / "ep_000007");
  testing::WriteBytes(tmp / "ep_000007/embeddings.npy", "junk");
  w.Write(MakeEpisode(7));
  const Dataset ds = OpenDataset(tmp.path());
  ExpectSameEpisode(LoadEpisode(ds, ds.metas[0]), MakeEpisode(7));
}

TEST(CrashSafety, ResumeMismatchIsAnError) {
  TempDir tmp;
  WriteDataset(tmp.path(), 1);
  DatasetInfo info = MakeInfo();
  info.suite = "other";
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(tmp.path(), info); }),
              AllOf(HasSubstr("dataset.json"), HasSubstr("suite"), HasSubstr("other")));
  info = MakeInfo();
  info.policy = "pi0";
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(tmp.path(), info); }), HasSubstr("policy"));
  info = MakeInfo();
  info.embed_dim = kD + 1;
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(tmp.path(), info); }), HasSubstr("embed_dim"));
  info = MakeInfo();
  info.action_dim = kA + 1;
  EXPECT_THAT(ErrorOf([&] { DatasetWriter w(tmp.path(), info); }), HasSubstr("action_dim"));
  // a failed open changes nothing
  EXPECT_EQ(OpenDataset(tmp.path()).metas.size(), 1u);
}

// --- validation: one corpus of bad datasets, each error names the file and the field ---

class Validation : public ::testing::Test {
 protected:
  void SetUp() override { WriteDataset(dir(), 3); }
  // back to the three good episodes
  void Reset() {
    for (const auto& e : fs::directory_iterator(dir())) fs::remove_all(e.path());
    WriteDataset(dir(), 3);
  }
  std::string dir() const { return tmp_.path(); }
  std::string manifest() const { return tmp_ / "dataset.json"; }
  std::string file(int id, const std::string& name) const {
    return dir() + "/" + EpisodeDirName(id) + "/" + name;
  }

  // edits dataset.json as JSON
  void Edit(const std::function<void(json&)>& fn) {
    json j = json::parse(testing::ReadBytes(manifest()));
    fn(j);
    testing::WriteBytes(manifest(), j.dump(2));
  }
  std::string OpenError() {
    return ErrorOf([&] { OpenDataset(dir()); });
  }
  std::string LoadError(int id) {
    return ErrorOf([&] {
      const Dataset ds = OpenDataset(dir());
      LoadEpisode(ds, ds.metas[static_cast<size_t>(id)]);
    });
  }
  // the episode's other episodes still load: errors are per episode
  void ExpectOthersLoad(int bad) {
    const Dataset ds = OpenDataset(dir());
    for (const auto& m : ds.metas) {
      if (m.id != bad) {
        EXPECT_NO_THROW(LoadEpisode(ds, m)) << m.id;
      }
    }
  }

  TempDir tmp_;
};

TEST_F(Validation, MissingManifest) {
  fs::remove(manifest());
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("missing file")));
  EXPECT_THAT(ErrorOf([&] { OpenDataset(dir() + "/nope"); }), HasSubstr("nope"));
}

TEST_F(Validation, MissingEpisodeFileAndFolder) {
  fs::remove(file(1, "actions.npy"));
  EXPECT_THAT(LoadError(1), AllOf(HasSubstr(file(1, "actions.npy")), HasSubstr("missing file")));
  ExpectOthersLoad(1);
  fs::remove(file(0, "token_entropy.npy"));
  EXPECT_THAT(LoadError(0), AllOf(HasSubstr("token_entropy.npy"), HasSubstr("has_tokens")));
  fs::remove(file(0, "inference_steps.npy"));
  EXPECT_THAT(LoadError(0), AllOf(HasSubstr("inference_steps.npy"), HasSubstr("has_samples")));
  fs::remove_all(dir() + "/ep_000002");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("ep_000002"), HasSubstr("missing episode folder")));
}

TEST_F(Validation, JsonSyntaxError) {
  testing::WriteBytes(manifest(), "{\"schema_version\": 1, \"suite\": ");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("JSON syntax error")));
  testing::WriteBytes(manifest(), "");
  EXPECT_THAT(OpenError(), HasSubstr("JSON syntax error"));
  testing::WriteBytes(manifest(), "[1, 2]");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("must be an object")));
}

TEST_F(Validation, MissingFields) {
  for (const char* key : {"suite", "policy", "embed_dim", "action_dim", "control_hz", "tasks",
                          "provenance", "episodes", "schema_version"}) {
    Reset();
    Edit([&](json& j) { j.erase(key); });
    EXPECT_THAT(OpenError(),
                AllOf(HasSubstr("dataset.json"), HasSubstr(std::string(key) + ": missing field")));
  }
  for (const char* key : {"id", "task", "seed", "success", "length", "onset_step", "failure_type",
                          "video", "has_layers", "has_samples", "has_tokens", "dir"}) {
    Reset();
    Edit([&](json& j) { j["episodes"][2].erase(key); });
    EXPECT_THAT(OpenError(),
                AllOf(HasSubstr("dataset.json"),
                      HasSubstr("episodes[2]." + std::string(key) + ": missing field")));
  }
  Reset();
  Edit([&](json& j) { j["tasks"][1].erase("instruction"); });
  EXPECT_THAT(OpenError(), HasSubstr("tasks[1].instruction: missing field"));
}

TEST_F(Validation, WronglyTypedFields) {
  struct Case {
    std::string pointer;
    json value;
    std::string field, what;
  };
  const std::vector<Case> cases = {
      {"/episodes/1/success", "yes", "episodes[1].success", "must be a boolean"},
      {"/episodes/1/length", 7.5, "episodes[1].length", "must be an integer"},
      {"/episodes/1/seed", -1, "episodes[1].seed", "must be a non-negative integer"},
      {"/episodes/1/seed", 1.0, "episodes[1].seed", "must be a non-negative integer"},
      {"/episodes/1/onset_step", "3", "episodes[1].onset_step", "integer or null"},
      {"/episodes/1/failure_type", 2, "episodes[1].failure_type", "must be a string"},
      {"/episodes/1/failure_type", "exploded", "episodes[1].failure_type", "exploded"},
      {"/episodes/1/dir", "../elsewhere", "episodes[1].dir", "relative path"},
      {"/episodes/1/id", -4, "episodes[1].id", "outside"},
      {"/embed_dim", 0, "embed_dim", "outside"},
      {"/embed_dim", "4", "embed_dim", "must be an integer"},
      {"/action_dim", true, "action_dim", "must be an integer"},
      {"/suite", 3, "suite", "must be a string"},
      {"/tasks", json::object(), "tasks", "must be an array"},
      {"/tasks/0/id", "0", "tasks[0].id", "must be an integer"},
      {"/provenance", "abc", "provenance", "must be an object"},
      {"/episodes", 3, "episodes", "must be an array"},
      {"/episodes/0", json::array(), "episodes[0]", "must be an object"},
      {"/episodes/1/length", 1e12, "episodes[1].length", "must be an integer"},
      {"/episodes/1/length", 5000000000LL, "episodes[1].length", "outside"},
  };
  for (const auto& c : cases) {
    Reset();
    Edit([&](json& j) { j[json::json_pointer(c.pointer)] = c.value; });
    EXPECT_THAT(OpenError(),
                AllOf(HasSubstr("dataset.json"), HasSubstr(c.field + ":"), HasSubstr(c.what)))
        << c.pointer << " = " << c.value.dump();
  }
}

TEST_F(Validation, UnknownKeys) {
  Edit([](json& j) { j["episodes"][1]["sucess"] = true; });
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr("dataset.json"), HasSubstr("episodes[1].sucess: unknown key")));
  Reset();
  Edit([](json& j) { j["embedding_dim"] = 4; });
  EXPECT_THAT(OpenError(), HasSubstr("embedding_dim: unknown key"));
  Reset();
  Edit([](json& j) { j["tasks"][0]["lang"] = "en"; });
  EXPECT_THAT(OpenError(), HasSubstr("tasks[0].lang: unknown key"));
}

TEST_F(Validation, UnknownSchemaVersion) {
  Edit([](json& j) { j["schema_version"] = 2; });
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("schema_version"),
                                 HasSubstr("unknown schema version 2")));
  Edit([](json& j) { j["schema_version"] = "1"; });
  EXPECT_THAT(OpenError(), HasSubstr("schema_version: must be an integer"));
}

TEST_F(Validation, DuplicateEpisodeId) {
  Edit([](json& j) { j["episodes"][2]["id"] = 0; });
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("episodes[2].id"),
                                 HasSubstr("duplicate episode id 0")));
  Reset();
  Edit([](json& j) { j["episodes"][2]["dir"] = "ep_000001"; });
  EXPECT_THAT(OpenError(), HasSubstr("episodes[2].dir"));
  Reset();
  Edit([](json& j) { j["tasks"][1]["id"] = 0; });
  EXPECT_THAT(OpenError(), HasSubstr("tasks[1].id: duplicate task id 0"));
}

TEST_F(Validation, TaskNotInTaskList) {
  Edit([](json& j) { j["episodes"][1]["task"] = 3; });
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("episodes[1].task"),
                                 HasSubstr("not in the task list")));
}

TEST_F(Validation, OnsetOutsideEpisodeOrOnSuccess) {
  Edit([](json& j) { j["episodes"][1]["onset_step"] = 7; });  // length 7
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("dataset.json"), HasSubstr("episodes[1].onset_step"),
                                 HasSubstr("outside [0, length)")));
  Edit([](json& j) { j["episodes"][1]["onset_step"] = -1; });
  EXPECT_THAT(OpenError(), HasSubstr("episodes[1].onset_step"));
  Edit([](json& j) { j["episodes"][0]["onset_step"] = 2; });  // episode 0 is a success
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("episodes[0].onset_step"), HasSubstr("success")));
  Reset();
  Edit([](json& j) { j["episodes"][0]["failure_type"] = "drop"; });
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("episodes[0].failure_type"), HasSubstr("success")));
}

TEST_F(Validation, BadNpyMagic) {
  std::string b = testing::ReadBytes(file(1, "embeddings.npy"));
  b[0] = 'P';
  testing::WriteBytes(file(1, "embeddings.npy"), b);
  EXPECT_THAT(LoadError(1), AllOf(HasSubstr(file(1, "embeddings.npy")), HasSubstr("bad magic")));
  ExpectOthersLoad(1);
}

TEST_F(Validation, BadNpyHeader) {
  std::string b = testing::ReadBytes(file(1, "actions.npy"));
  b.replace(b.find("'shape'"), 7, "'shapf'");
  testing::WriteBytes(file(1, "actions.npy"), b);
  EXPECT_THAT(LoadError(1), AllOf(HasSubstr("actions.npy"), HasSubstr("malformed npy header")));
}

TEST_F(Validation, WrongDtype) {
  const std::vector<int32_t> ints(7 * kA, 1);
  WriteNpyI32(file(1, "actions.npy"), {7, kA}, ints.data());
  EXPECT_THAT(LoadError(1),
              AllOf(HasSubstr("actions.npy"), HasSubstr("dtype"), HasSubstr("float32")));
  const std::vector<float> floats(3, 1.0f);
  WriteNpyF32(file(0, "inference_steps.npy"), {3}, floats.data());
  EXPECT_THAT(LoadError(0),
              AllOf(HasSubstr("inference_steps.npy"), HasSubstr("dtype"), HasSubstr("int32")));
}

TEST_F(Validation, ShapeDisagreesWithManifest) {
  struct Case {
    int id;
    std::string name;
    std::vector<int64_t> shape;
    std::string meaning;
  };
  // ep 0: T = 6 with layers [6, 2, d], samples [3, 5, 1, A], tokens [6, 7]; ep 1: T = 7
  const std::vector<Case> cases = {
      {1, "embeddings", {7, kD + 1}, "embed_dim"},
      {1, "embeddings", {8, kD}, "length"},
      {1, "embeddings", {7, kD, 1}, "rank"},
      {1, "actions", {7, kA - 1}, "action_dim"},
      {0, "layers", {6, 2, kD - 1}, "embed_dim"},
      {0, "layers", {5, 2, kD}, "length"},
      {0, "layers", {6, 0, kD}, "L >= 1"},
      {0, "samples", {3, 5, 1, kA + 2}, "action_dim"},
      {0, "samples", {3, 5, kA}, "rank"},
      {0, "token_prob", {5, 7}, "length"},
      {0, "token_entropy", {6, 6}, "K = token_prob.shape[1]"},
  };
  for (const auto& c : cases) {
    Reset();
    TensorF t;
    t.shape = c.shape;
    t.data.assign(static_cast<size_t>(t.size()), 0.5f);
    WriteNpyF32(file(c.id, c.name + ".npy"), c.shape, t.data.data());
    EXPECT_THAT(LoadError(c.id), AllOf(HasSubstr(file(c.id, c.name + ".npy")), HasSubstr("shape"),
                                       HasSubstr(c.meaning)))
        << c.name;
  }
  // inference_steps must have M entries
  const std::vector<int32_t> steps = {0, 1};
  WriteNpyI32(file(0, "inference_steps.npy"), {2}, steps.data());
  EXPECT_THAT(LoadError(0),
              AllOf(HasSubstr("inference_steps.npy"), HasSubstr("shape"), HasSubstr("M")));
  // the manifest's length is what the arrays are checked against
  Reset();
  Edit([](json& j) { j["episodes"][1]["length"] = 9; });
  EXPECT_THAT(LoadError(1), AllOf(HasSubstr("embeddings.npy"), HasSubstr("length 9")));
}

TEST_F(Validation, InferenceStepsOutsideEpisode) {
  const std::vector<int32_t> steps = {0, 6, 2};  // T = 6
  WriteNpyI32(file(0, "inference_steps.npy"), {3}, steps.data());
  EXPECT_THAT(LoadError(0),
              AllOf(HasSubstr("inference_steps.npy"), HasSubstr("inference_steps[1] = 6"),
                    HasSubstr("outside [0, T)")));
  const std::vector<int32_t> neg = {0, -1, 2};
  WriteNpyI32(file(0, "inference_steps.npy"), {3}, neg.data());
  EXPECT_THAT(LoadError(0), HasSubstr("inference_steps[1] = -1"));
}

TEST_F(Validation, TruncatedData) {
  for (const char* name : {"samples.npy", "embeddings.npy", "token_prob.npy"}) {
    const std::string b = testing::ReadBytes(file(0, name));
    testing::WriteBytes(file(0, name), b.substr(0, b.size() - 5));
    EXPECT_THAT(LoadError(0), AllOf(HasSubstr(file(0, name)), HasSubstr("truncated"))) << name;
    testing::WriteBytes(file(0, name), b + "extra");
    EXPECT_THAT(LoadError(0), AllOf(HasSubstr(file(0, name)), HasSubstr("oversized"))) << name;
    testing::WriteBytes(file(0, name), b);
  }
}

TEST_F(Validation, NonFiniteValues) {
  MatrixF emb = Ramp(7, kD, 1.0f);
  emb(3, 2) = std::numeric_limits<float>::quiet_NaN();
  WriteNpyF32(file(1, "embeddings.npy"), {7, kD}, emb.data());
  EXPECT_THAT(LoadError(1), AllOf(HasSubstr(file(1, "embeddings.npy")), HasSubstr("NaN"),
                                  HasSubstr("flat index 14")));
  MatrixF tok = Ramp(6, 7, 0.1f);
  tok(5, 6) = -std::numeric_limits<float>::infinity();
  WriteNpyF32(file(0, "token_prob.npy"), {6, 7}, tok.data());
  EXPECT_THAT(LoadError(0), AllOf(HasSubstr("token_prob.npy"), HasSubstr("Inf")));
  TensorF layers = RampTensor({6, 2, kD}, 0);
  layers.at({1, 1, 1}) = std::numeric_limits<float>::infinity();
  WriteNpyF32(file(0, "layers.npy"), layers.shape, layers.data.data());
  EXPECT_THAT(LoadError(0), AllOf(HasSubstr("layers.npy"), HasSubstr("Inf")));
}

}  // namespace
}  // namespace fdb::core
