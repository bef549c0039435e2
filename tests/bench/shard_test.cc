#include "bench/merge.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "bench/collect.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Root(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("fdb_shard_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// two tasks, three episodes each, the openvla stand-in with every optional array (layers,
// samples, tokens) and one video per task
CollectConfig Small(const std::string& out, Shard shard = {}) {
  CollectConfig c;
  c.suite = "libero10";
  c.tasks = {0, 3};
  c.policy = "openvla";
  c.layers = true;
  c.episodes_per_task = 3;
  c.seed = 11;
  c.video_per_task = 1;
  c.video_size = 32;
  c.jobs = 2;
  c.shard = shard;
  c.out = out;
  c.quiet = true;
  return c;
}

// every file under dir but the manifest and the writer's lock, by relative path
std::map<std::string, std::string> Files(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name == "dataset.json" || name == ".lock") continue;
    files[fs::relative(e.path(), dir).string()] = core::ReadFile(e.path().string());
  }
  return files;
}

// the manifest without its provenance (which says when and how each was made)
nlohmann::json ManifestSansProvenance(const std::string& dir) {
  nlohmann::json j = nlohmann::json::parse(core::ReadFile(dir + "/dataset.json"));
  j.erase("provenance");
  return j;
}

// what differs between two MP4 files: the first differing byte, then the decoded frames (the
// first frame that differs and by how much), so that a failure tells an encoder difference
// from a rendering one
std::string VideoDifference(const std::string& a, const std::string& b, const std::string& bytes_a,
                            const std::string& bytes_b) {
  std::ostringstream out;
  size_t at = 0;
  while (at < bytes_a.size() && at < bytes_b.size() && bytes_a[at] == bytes_b[at]) ++at;
  out << "sizes " << bytes_a.size() << " and " << bytes_b.size() << ", first differing byte " << at;
  cv::VideoCapture ca(a, cv::CAP_FFMPEG), cb(b, cv::CAP_FFMPEG);
  cv::Mat fa, fb;
  for (int frame = 0;; ++frame) {
    const bool ra = ca.read(fa), rb = cb.read(fb);
    if (!ra || !rb) {
      out << "; decoded frames identical" << (ra == rb ? "" : " up to where one ends") << " (" << frame << ")";
      break;
    }
    if (cv::norm(fa, fb, cv::NORM_INF) > 0) {
      out << "; decoded frame " << frame << " differs, by up to " << cv::norm(fa, fb, cv::NORM_INF)
          << " in " << cv::countNonZero(cv::Mat(fa != fb).reshape(1)) << " values";
      break;
    }
  }
  return out.str();
}

std::string Info(const std::string& dir) {
  std::ostringstream out;
  PrintInfo(core::OpenDataset(dir), out);
  return out.str();
}

TEST(ShardTest, ParseShardTakesIOverNAndNamesTheOptionOtherwise) {
  EXPECT_EQ(ParseShard("0/1").count, 1);
  const Shard s = ParseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_TRUE(s.Holds(7));
  EXPECT_FALSE(s.Holds(8));
  for (const char* bad : {"", "3", "2/2", "0/0", "-1/2", "a/b", "1/2/3", "/2", "1/", " 1/2"}) {
    try {
      ParseShard(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("--shard")) << bad;
    }
  }
}

// The test: shards merged are the unsharded collection's bytes; a missing shard is
// reported by info and merging it in later repairs the dataset.
TEST(ShardTest, MergedShardsAreTheUnshardedBytesAndAMissingShardIsReportedThenRepaired) {
  const std::string root = Root("merge");
  Collect(Small(root + "/whole"));
  const CollectSummary s0 = Collect(Small(root + "/s0", {0, 2}));
  const CollectSummary s1 = Collect(Small(root + "/s1", {1, 2}));
  // ids 0..2 (task 0) and 9..11 (task 3): shard 0 holds the even ones
  EXPECT_EQ(s0.episodes, 3);
  EXPECT_EQ(s1.episodes, 3);
  for (const core::EpisodeMeta& m : core::OpenDataset(root + "/s0").metas) EXPECT_EQ(m.id % 2, 0);
  EXPECT_THAT(Info(root + "/s0"), HasSubstr("complete  3 of 3 expected episodes"));

  // only shard 0: info names what is missing and which shard to rerun
  MergeSummary m = Merge({{root + "/s0"}, root + "/merged", true});
  EXPECT_EQ(m.added, 3);
  EXPECT_EQ(m.completeness.missing, (std::vector<int>{1, 9, 11}));
  const std::string partial = Info(root + "/merged");
  EXPECT_THAT(partial, HasSubstr("3 of 6 expected episodes; MISSING 3 (ids 1 9 11) of shard 1/2 (3)"));

  // shard 1 merged in, with shard 0 again (its episodes are byte-identical duplicates)
  m = Merge({{root + "/s1", root + "/s0"}, root + "/merged", true});
  EXPECT_EQ(m.added, 3);
  EXPECT_EQ(m.duplicates, 3);  // shard 0 again, already in merged
  EXPECT_TRUE(m.completeness.missing.empty());
  EXPECT_THAT(Info(root + "/merged"), HasSubstr("complete  6 of 6 expected episodes\n"));

  const auto whole = Files(root + "/whole"), merged = Files(root + "/merged");
  EXPECT_EQ(whole.size(), merged.size());
  EXPECT_EQ(whole.count("videos/ep_000009.mp4"), 1u);
  for (const auto& [path, bytes] : whole) {
    ASSERT_EQ(merged.count(path), 1u) << path;
    if (merged.at(path) == bytes) continue;
    ADD_FAILURE() << path << " differs"
                  << (path.ends_with(".mp4") ? ": " + VideoDifference(root + "/whole/" + path, root + "/merged/" + path,
                                                                     bytes, merged.at(path))
                                             : "");
    continue;
  }
  EXPECT_EQ(ManifestSansProvenance(root + "/whole"), ManifestSansProvenance(root + "/merged"));
  const nlohmann::json prov = core::OpenDataset(root + "/merged").info.provenance;
  EXPECT_EQ(prov["merged"]["shards"], nlohmann::json::array({0, 1}));
  EXPECT_FALSE(prov.contains("shard"));
  fs::remove_all(root);
}

TEST(ShardTest, MergeRefusesOtherCollectionsAndDifferingDuplicatesBeforeWritingAnything) {
  const std::string root = Root("refuse");
  Collect(Small(root + "/s0", {0, 2}));
  CollectConfig other = Small(root + "/seed12", {1, 2});
  other.seed = 12;
  Collect(other);
  auto expect_refused = [&](const std::vector<std::string>& inputs, const std::string& what) {
    try {
      Merge({inputs, root + "/out", true});
      ADD_FAILURE() << "merged " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
    EXPECT_FALSE(fs::exists(root + "/out")) << "partial output after refusing " << what;
  };
  expect_refused({root + "/s0", root + "/seed12"}, "provenance.seed");

  // a copy of shard 0 with one array changed: the same id with other bytes
  fs::copy(root + "/s0", root + "/s0copy", fs::copy_options::recursive);
  const std::string actions = root + "/s0copy/ep_000002/actions.npy";
  std::string bytes = core::ReadFile(actions);
  bytes.back() ^= 1;
  core::WriteFileAtomic(actions, bytes);
  expect_refused({root + "/s0", root + "/s0copy"}, "episode 2 is in");
  expect_refused({root + "/s0", root + "/s0copy"}, "actions.npy differs");

  // not a collection; the output given as an input; no inputs
  core::DatasetInfo info;
  info.suite = "libero10";
  info.policy = "replay";
  info.embed_dim = 4;
  info.action_dim = 7;
  info.tasks = {{0, "t", "do it"}};
  { core::DatasetWriter w(root + "/converted", info); }
  expect_refused({root + "/converted"}, "provenance.episodes_per_task: missing");
  EXPECT_THROW(Merge({{root + "/s0"}, root + "/s0", true}), Error);
  EXPECT_THROW(Merge({{}, root + "/out", true}), Error);

  // collect refuses to resume a folder with another shard, or an episode count that renumbers
  // its episodes (task 3's ids are 9..11 with 3 a task, 12..15 with 4)
  EXPECT_THROW(Collect(Small(root + "/s0", {1, 2})), Error);
  CollectConfig more = Small(root + "/s0", {0, 2});
  more.episodes_per_task = 4;
  try {
    Collect(more);
    ADD_FAILURE() << "resumed with another episode count";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("provenance.episodes_per_task"));
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace fdb::bench
