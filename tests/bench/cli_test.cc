#include "bench/cli.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {
namespace {

using ::testing::HasSubstr;

const std::vector<OptionSpec> kSpecs = {{"episodes", true, ""}, {"task", true, ""}, {"quiet", false, ""}};

TEST(CliTest, ParsesValuesFlagsAndLists) {
  const char* argv[] = {"fdbench", "collect", "--episodes", "12", "--task=0,3", "--quiet", "pos"};
  Args a("collect", kSpecs, 7, argv, 2);
  EXPECT_EQ(a.Int("episodes", 0), 12);
  EXPECT_EQ(a.IntList("task"), (std::vector<int>{0, 3}));
  EXPECT_TRUE(a.Has("quiet"));
  EXPECT_EQ(a.Int("missing", 5), 5);
  EXPECT_EQ(a.positional(), (std::vector<std::string>{"pos"}));
  EXPECT_EQ(a.StrList("task"), (std::vector<std::string>{"0", "3"}));
  EXPECT_TRUE(a.StrList("missing").empty());
  for (const char* list : {"a,,b", ",a", "a,", ""}) {
    const char* lists[] = {"fdbench", "collect", "--task", list};
    Args b("collect", kSpecs, 4, lists, 2);
    EXPECT_THAT([&] { b.StrList("task"); }, ::testing::ThrowsMessage<Error>(HasSubstr("--task has an empty item"))) << list;
  }
}

TEST(CliTest, UnknownOptionsAndBadNumbersNameTheOption) {
  const char* unknown[] = {"fdbench", "collect", "--epsiodes", "3"};
  EXPECT_THAT([&] { Args("collect", kSpecs, 4, unknown, 2); },
              ::testing::ThrowsMessage<Error>(HasSubstr("--epsiodes")));
  const char* missing[] = {"fdbench", "collect", "--episodes"};
  EXPECT_THAT([&] { Args("collect", kSpecs, 3, missing, 2); },
              ::testing::ThrowsMessage<Error>(HasSubstr("needs a value")));
  const char* bad[] = {"fdbench", "collect", "--episodes", "12x"};
  Args a("collect", kSpecs, 4, bad, 2);
  EXPECT_THAT([&] { a.Int("episodes", 0); }, ::testing::ThrowsMessage<Error>(HasSubstr("--episodes")));
  const char* neg[] = {"fdbench", "collect", "--episodes", "-3"};
  Args b("collect", kSpecs, 4, neg, 2);
  EXPECT_THROW(b.U64("episodes", 0), Error);
}

int RunFdbench(const std::string& args) {
  const std::string cmd = std::string(FDBENCH_BINARY) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

TEST(CliTest, ExecutableExitsNonZeroOnBadInputWithoutOutput) {
  const std::string out = (std::filesystem::temp_directory_path() / "fdb_cli_out").string();
  std::filesystem::remove_all(out);
  EXPECT_NE(RunFdbench("collect --episodes 1 --bogus 1 --out " + out), 0);
  EXPECT_NE(RunFdbench("collect --episodes 1 --task 77 --quiet --out " + out), 0);
  EXPECT_FALSE(std::filesystem::exists(out + "/dataset.json"));
  EXPECT_NE(RunFdbench("info /nonexistent/dataset"), 0);
  EXPECT_NE(RunFdbench("frobnicate"), 0);
  EXPECT_EQ(RunFdbench("--help"), 0);
  // closed-loop's --sweep-configs: a JSON object of config objects, or an error naming the file
  const std::string cfg = (std::filesystem::temp_directory_path() / "fdb_cli_sweep.json").string();
  const std::string log = (std::filesystem::temp_directory_path() / "fdb_cli_sweep.log").string();
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"[1, 2]", "must be a JSON object"}, {"{\"knn\": 3}", "the config of knn is not a JSON object"}, {"{", "not JSON"}}) {
    core::WriteFileAtomic(cfg, text);
    const std::string cmd = std::string(FDBENCH_BINARY) + " closed-loop --suite libero10 --policy pi0 --on-alarm stop "
                            "--train-data /nonexistent --sweep --sweep-methods knn --sweep-configs " + cfg + " --out " + out +
                            " > " + log + " 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_NE(WEXITSTATUS(status), 0) << text;
    const std::string said = core::ReadFile(log);
    EXPECT_THAT(said, HasSubstr(cfg)) << text;
    EXPECT_THAT(said, HasSubstr(message)) << said;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/closed_loop.json"));
  std::filesystem::remove(cfg);
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace fdb::bench
