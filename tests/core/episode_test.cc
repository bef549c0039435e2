#include "core/episode.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace fdb::core {
namespace {

TEST(TensorF, SizeAndCOrderIndexing) {
  TensorF t;
  t.shape = {2, 3, 4};
  t.data.resize(24);
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = static_cast<float>(i);
  EXPECT_EQ(t.size(), 24);
  EXPECT_EQ(t.at({0, 0, 0}), 0.0f);
  EXPECT_EQ(t.at({1, 2, 3}), 23.0f);
  EXPECT_EQ(t.at({1, 0, 2}), 14.0f);
  t.at({0, 1, 1}) = -1.0f;
  EXPECT_EQ(t.data[5], -1.0f);
  const TensorF& c = t;
  EXPECT_EQ(c.at({0, 1, 1}), -1.0f);

  TensorF scalar;
  scalar.data = {4.0f};
  EXPECT_EQ(scalar.size(), 1);
  EXPECT_EQ(scalar.at({}), 4.0f);
}

TEST(TensorFDeathTest, OutOfBoundsAndWrongRankAbort) {
  TensorF t;
  t.shape = {2, 3};
  t.data.resize(6);
  EXPECT_DEATH(t.at({2, 0}), "FDB_CHECK failed: .*out of range");
  EXPECT_DEATH(t.at({0, -1}), "FDB_CHECK failed");
  EXPECT_DEATH(t.at({0}), "FDB_CHECK failed: .*rank");
}

TEST(FailureType, NamesRoundTrip) {
  const std::vector<std::pair<FailureType, std::string>> all = {
      {FailureType::kNone, "none"},
      {FailureType::kDrop, "drop"},
      {FailureType::kWrongObject, "wrong-object"},
      {FailureType::kCollision, "collision"},
      {FailureType::kStuck, "stuck"},
      {FailureType::kGoalViolation, "goal-violation"},
      {FailureType::kOther, "other"}};
  for (const auto& [type, name] : all) {
    EXPECT_EQ(FailureTypeName(type), name);
    EXPECT_EQ(ParseFailureType(name), type);
  }
  try {
    ParseFailureType("explosion");
    FAIL() << "expected fdb::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("explosion"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("wrong-object"));
  }
}

TEST(CheckDeathTest, MessageNamesExpressionFileAndLine) {
  EXPECT_DEATH(FDB_CHECK_MSG(1 + 1 == 3, "arithmetic"),
               "FDB_CHECK failed: 1 \\+ 1 == 3 at .*episode_test.cc:[0-9]+: arithmetic");
  EXPECT_DEATH(FDB_CHECK(false), "FDB_CHECK failed: false at .*episode_test.cc:[0-9]+");
}

}  // namespace
}  // namespace fdb::core
