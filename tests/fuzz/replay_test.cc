// Replays every committed fuzz input through its target in the normal build (no clang needed):
// the seed corpora (tests/fuzz/corpus/<target>/) and every input that ever crashed a target
// (tests/fuzz/regressions/<target>/). A crash or an exception other than fdb::Error fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/fuzz/targets.h"

namespace fdb::fuzz {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class Replay : public ::testing::TestWithParam<std::string> {};

TEST_P(Replay, CorpusAndRegressionsRaiseOnlyFdbErrors) {
  const Target& t = FindTarget(GetParam());
  const fs::path root = FDB_FUZZ_DIR;
  int inputs = 0, accepted_seeds = 0, ok_seeds = 0;
  for (const char* part : {"corpus", "regressions"}) {
    const fs::path dir = root / part / t.name;
    if (!fs::exists(dir)) continue;
    for (const auto& f : fs::directory_iterator(dir)) {
      const std::string bytes = Bytes(f.path());
      const bool accepted = RunOne(t, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      ++inputs;
      // seeds named ok_* are valid files the project writes: the reader must accept them, so
      // the fuzzer starts from inputs that reach past the first checks
      if (f.path().filename().string().rfind("ok_", 0) == 0) {
        ++ok_seeds;
        accepted_seeds += accepted;
        EXPECT_TRUE(accepted) << f.path();
      }
    }
  }
  EXPECT_GT(ok_seeds, 0) << "no valid seed for " << t.name;
  EXPECT_EQ(accepted_seeds, ok_seeds);
  EXPECT_GT(inputs, 0);
}

INSTANTIATE_TEST_SUITE_P(Targets, Replay,
                         ::testing::Values("npy", "manifest", "init-states", "detector", "hns-checkpoint",
                                           "policy-file", "score-csv", "score-export", "table-json", "cli"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(Replay, EveryTargetIsReplayed) { EXPECT_EQ(Targets().size(), 10u); }

}  // namespace
}  // namespace fdb::fuzz
