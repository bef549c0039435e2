#include "bench/cluster.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace fdb::bench::cluster {
namespace {

using ::testing::HasSubstr;

// In one process (ctest does not start the suite under mpirun) RunItems runs every item here,
// largest expected cost first; the MPI paths are tests/mpi's (scripts/mpi_check.sh).
TEST(Cluster, OneProcessRunsItemsLargestFirstAndNamesAFailure) {
  EXPECT_EQ(Rank(), 0);
  EXPECT_EQ(Size(), 1);
  EXPECT_FALSE(Active());
  std::vector<std::string> order;
  RunItems({{"fit", {{"k", 1}}, "small", 1.0}, {"fit", {{"k", 2}}, "large", 9.0}, {"fit", {{"k", 3}}, "mid", 4.0},
            {"fit", {{"k", 4}}, "mid too", 4.0}},
           [&](const Item& it) { order.push_back(it.name + "/" + std::to_string(it.spec.at("k").get<int>())); });
  EXPECT_EQ(order, (std::vector<std::string>{"large/2", "mid/3", "mid too/4", "small/1"}));  // ties keep their order
  order.clear();
  try {
    RunItems({{"collect", nullptr, "shard 0/2", 2.0}, {"collect", nullptr, "shard 1/2", 1.0}}, [&](const Item& it) {
      order.push_back(it.name);
      if (it.name == "shard 0/2") throw Error("disk full");
    });
    FAIL() << "a failing item must fail the run";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("work item shard 0/2 failed on rank 0: disk full"));
  }
  EXPECT_EQ(order, std::vector<std::string>{"shard 0/2"}) << "no item runs after a failure";
  EXPECT_EQ(Serve([](const Item&) { FAIL() << "rank 0 serves nothing"; }), 0);
  StopWorkers();  // nothing to stop
}

}  // namespace
}  // namespace fdb::bench::cluster
