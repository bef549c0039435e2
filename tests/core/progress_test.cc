#include "core/progress.h"

#include <gtest/gtest.h>

namespace fdb::core {
namespace {

TEST(ProgressBar, FormatKnownAnswers) {
  // 12 of 50 in 4 s: 3.0/s, 38 left -> 12.67 s -> 0:13
  EXPECT_EQ(ProgressBar::Format("collect", 12, 50, 4.0, "success 87%", 10),
            "collect  12/50  [==>       ]  3.0/s  ETA 0:13  success 87%");
  EXPECT_EQ(ProgressBar::Format("train", 0, 100, 0.0, "", 10),
            "train  0/100  [>         ]  0.0/s  ETA -:--");
  EXPECT_EQ(ProgressBar::Format("eval", 100, 100, 50.0, "", 10),
            "eval  100/100  [==========]  2.0/s  ETA 0:00");
  // 1 of 1000 in 2 s: 999 * 2 s = 1998 s = 33:18
  EXPECT_EQ(ProgressBar::Format("x", 1, 1000, 2.0, "", 4), "x  1/1000  [>   ]  0.5/s  ETA 33:18");
  // default width is 30
  const std::string line = ProgressBar::Format("d", 15, 30, 1.0, "");
  EXPECT_NE(line.find("[" + std::string(15, '=') + ">" + std::string(14, ' ') + "]"),
            std::string::npos)
      << line;
}

TEST(ProgressBar, QuietBarsStayQuiet) {
  ProgressBar bar("quiet", 10, /*quiet=*/true);
  EXPECT_FALSE(bar.enabled());
  for (int i = 0; i < 10; ++i) bar.Tick();
  bar.SetStatus("done");
  // under ctest stderr is not a terminal, so even a loud bar is disabled
  if (!StderrIsTerminal()) {
    ProgressBar loud("loud", 3);
    EXPECT_FALSE(loud.enabled());
  }
}

}  // namespace
}  // namespace fdb::core
