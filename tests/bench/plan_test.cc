#include "bench/plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Plan, LongestProcessingTimeFirstKnownAnswers) {
  // 5 -> A, 4 -> B, 3 -> B (7), 3 -> A (8), 3 -> B (10): makespan 10, lower bound 9
  EXPECT_DOUBLE_EQ(LptMakespan({3, 5, 3, 4, 3}, 2), 10.0);
  EXPECT_DOUBLE_EQ(LptMakespan({3, 5, 3, 4, 3}, 1), 18.0);
  EXPECT_DOUBLE_EQ(LptMakespan({3, 5, 3, 4, 3}, 8), 5.0);  // more nodes than items: the longest
  EXPECT_DOUBLE_EQ(LptMakespan({}, 4), 0.0);
  EXPECT_THROW(LptMakespan({1}, 0), Error);
}

TEST(Plan, ReadsTheRunsCacheAndPredictsEachNodeCount) {
  const fs::path run = fs::temp_directory_path() / ("fdb_plan_" + std::to_string(::getpid()));
  fs::remove_all(run);
  const double secs[] = {3, 5, 3, 4, 3};
  for (int i = 0; i < 5; ++i)
    core::WriteFileAtomic((run / "cache" / (i < 3 ? "libero10-openvla" : "vlabench-pi05") / ("k" + std::to_string(i) + ".json")).string(),
                          nlohmann::json{{"label", "m" + std::to_string(i)}, {"method", "knn"}, {"split_seed", i},
                                         {"fit_seconds", secs[i] - 1}, {"score_seconds", 1.0}}.dump());
  // a detector file beside the entries is not an item
  core::WriteFileAtomic((run / "cache" / "vlabench-pi05" / "x.hns").string(), "binary");
  const auto items = ReadPlanItems(run.string());
  ASSERT_EQ(items.size(), 5u);
  const Plan p = MakePlan(items, {1, 2, 8});
  EXPECT_EQ(p.items, 5);
  EXPECT_DOUBLE_EQ(p.total, 18.0);
  EXPECT_EQ(p.longest.label, "m1");
  EXPECT_EQ(p.longest.dataset, "libero10-openvla");
  ASSERT_EQ(p.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(p.rows[1].makespan, 10.0);
  EXPECT_DOUBLE_EQ(p.rows[1].lower_bound, 9.0);
  EXPECT_DOUBLE_EQ(p.rows[2].lower_bound, 5.0);

  // a paper run's closed-loop stage is one item per dataset, with its stamp's seconds
  core::WriteFileAtomic((run / "closed_loop" / "libero10-pi0" / "paper_stage.json").string(),
                        nlohmann::json{{"key", {{"seed", 1}}}, {"seconds", 7.5}, {"figure", true}}.dump());
  const auto with_loop = ReadPlanItems(run.string());
  ASSERT_EQ(with_loop.size(), 6u);
  EXPECT_EQ(with_loop.back().method, "closed-loop");
  EXPECT_EQ(with_loop.back().dataset, "libero10-pi0");
  EXPECT_EQ(MakePlan(with_loop, {1}).longest.label, "closed loop");
  EXPECT_DOUBLE_EQ(MakePlan(with_loop, {1}).total, 25.5);
  // records without their seconds (older runs) leave the stage one item
  const fs::path eps = run / "closed_loop" / "libero10-pi0" / "episodes";
  core::WriteFileAtomic((eps / "ep_0.json").string(), nlohmann::json{{"episode", {{"id", 0}}}, {"steps", 9}}.dump());
  EXPECT_EQ(ReadPlanItems(run.string()).size(), 6u);
  // with them, each episode is an item, and the stamp's preparation one more
  core::WriteFileAtomic((run / "closed_loop" / "libero10-pi0" / "paper_stage.json").string(),
                        nlohmann::json{{"key", {{"seed", 1}}}, {"seconds", 7.5}, {"prepare_seconds", 1.5}, {"figure", true}}.dump());
  for (int id : {0, 3, 12})
    core::WriteFileAtomic((eps / ("ep_" + std::to_string(id) + ".json")).string(),
                          nlohmann::json{{"episode", {{"id", id}}}, {"seconds", 1.0 + id}}.dump());
  const auto per_episode = ReadPlanItems(run.string());
  ASSERT_EQ(per_episode.size(), 9u);
  double loop_total = 0;
  for (size_t i = 5; i < per_episode.size(); ++i) {
    EXPECT_EQ(per_episode[i].method, "closed-loop");
    EXPECT_EQ(per_episode[i].dataset, "libero10-pi0");
    loop_total += per_episode[i].seconds;
  }
  EXPECT_DOUBLE_EQ(loop_total, 1.5 + 1 + 4 + 13);
  const Plan pe = MakePlan(per_episode, {1});
  EXPECT_EQ(pe.longest.label, "closed loop episode 12");
  EXPECT_DOUBLE_EQ(pe.total, 18.0 + 19.5);
  core::WriteFileAtomic((eps / "ep_4.json").string(), "{\"seconds\": ");
  EXPECT_THAT([&] { ReadPlanItems(run.string()); }, ::testing::ThrowsMessage<Error>(HasSubstr("ep_4.json")));
  fs::remove_all(run / "closed_loop");

  core::WriteFileAtomic((run / "cache" / "vlabench-pi05" / "bad.json").string(), "{\"fit_seconds\": ");
  EXPECT_THAT([&] { ReadPlanItems(run.string()); }, ::testing::ThrowsMessage<Error>(HasSubstr("bad.json")));
  EXPECT_THAT([&] { ReadPlanItems((run / "nothing").string()); }, ::testing::ThrowsMessage<Error>(HasSubstr("is not a folder")));
  fs::remove_all(run);
}

}  // namespace
}  // namespace fdb::bench
