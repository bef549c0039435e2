#include "bench/report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "sim/video.h"
#include "tests/core/test_util.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using core::testing::ErrorOf;
using core::testing::ReadBytes;

Table SmallTable() {
  Table t;
  t.id = "table1_demo";
  t.title = "Table 1: demo";
  t.caption = "1 seed";
  t.columns = {{{"", "method"}}, {{"openvla", "bACC"}}, {{"openvla", "AUC"}}};
  t.rows = {{TextCell("ours"), NumberCell(71.2, 2.1), NumberCell(0.81, 0.02, 2)},
            {TextCell("rnd"), NumberCell(50.0), TextCell("skipped", "needs <GPU>")}};
  return t;
}

// the files a page links: tables, a figure, a video and its curve
void WriteAssets(const core::testing::TempDir& dir) {
  WriteTable(SmallTable(), dir / "tables");
  fs::create_directories(dir / "figs");
  cv::Mat img(120, 200, CV_8UC3);
  cv::randu(img, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
  ASSERT_TRUE(cv::imwrite(dir / "figs/curve.png", img));
  ASSERT_TRUE(cv::imwrite(dir / "figs/heat map#1.png", img));  // a name that needs escaping
  sim::VideoWriter w(dir / "videos/ep 0.mp4", 64, 48, 10.0);
  sim::Image frame;
  frame.width = 64;
  frame.height = 48;
  for (int f = 0; f < 10; ++f) {
    frame.rgb.assign(64 * 48 * 3, static_cast<uint8_t>(20 * f));
    w.Write(frame, "step " + std::to_string(f));
  }
  w.Close();
}

Report DemoReport() {
  Report r("fdbench <demo> report");
  r.Section("tables", "Tables");
  r.Paragraph("Scores are mean ± sd over seeds & tasks.");
  r.AddTable(SmallTable());
  r.Section("figures", "Figures");
  r.AddFigure("figs/heat map#1.png", "bACC heatmap");
  r.Section("videos", "Rollouts");
  r.AddVideo("videos/ep 0.mp4", "figs/curve.png", "episode 0: failure at step 6");
  r.Provenance({{"git", "abc123"}, {"command", "fdbench report --out <dir>"}});
  return r;
}

// runs scripts/check-report.sh; returns its exit status, its output in *out
int CheckReport(const std::string& args, const std::string& log, std::string* out) {
  const std::string cmd =
      std::string(FDB_SOURCE_DIR) + "/scripts/check-report.sh " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  *out = ReadBytes(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReportTest, PageHoldsEverythingEscaped) {
  core::testing::TempDir dir;
  WriteAssets(dir);
  const Report r = DemoReport();
  EXPECT_EQ(r.table_ids(), std::vector<std::string>{"table1_demo"});
  r.Write(dir / "index.html");
  const std::string html = ReadBytes(dir / "index.html");
  EXPECT_THAT(html, HasSubstr("<title>fdbench &lt;demo&gt; report</title>"));
  EXPECT_THAT(html, HasSubstr("<table id=\"table1_demo\" class=\"fdb-table\">"));
  EXPECT_THAT(html, HasSubstr("title=\"needs &lt;GPU&gt;\""));
  for (const char* ext : {"md", "tex", "csv", "json"}) {
    EXPECT_THAT(html, HasSubstr(std::string("<a href=\"tables/table1_demo.") + ext + "\">"));
  }
  EXPECT_THAT(html, HasSubstr("mean ± sd over seeds &amp; tasks"));
  EXPECT_THAT(html, HasSubstr("<img src=\"figs/heat%20map%231.png\" alt=\"bACC heatmap\">"));
  EXPECT_THAT(html, HasSubstr("<video controls muted preload=\"metadata\">"
                              "<source src=\"videos/ep%200.mp4\" type=\"video/mp4\"></video>"));
  EXPECT_THAT(html, HasSubstr("<img src=\"figs/curve.png\""));
  EXPECT_THAT(html, HasSubstr("<pre class=\"fdb-provenance\">"));
  EXPECT_THAT(html, HasSubstr("fdbench report --out &lt;dir&gt;"));
  EXPECT_THAT(html, HasSubstr("<a href=\"#videos\">Rollouts</a>"));
  EXPECT_THAT(html, HasSubstr("brokenImages"));
  // self-contained: no external stylesheet, script or font
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  EXPECT_THAT(html, Not(HasSubstr("<link")));
  EXPECT_THAT(html, Not(HasSubstr("<script src")));
}

TEST(ReportTest, WriteNamesAMissingFileAndWritesNothing) {
  core::testing::TempDir dir;
  WriteAssets(dir);
  Report r = DemoReport();
  r.AddFigure("figs/missing.png", "not rendered");
  const std::string msg = ErrorOf([&] { r.Write(dir / "index.html"); });
  EXPECT_THAT(msg, HasSubstr("figs/missing.png"));
  EXPECT_FALSE(fs::exists(dir / "index.html"));

  // the table files count as references too
  Report t("tables only");
  Table other = SmallTable();
  other.id = "not_written";
  t.AddTable(other);
  EXPECT_THAT(ErrorOf([&] { t.Write(dir / "t.html"); }), HasSubstr("tables/not_written.md"));
  EXPECT_FALSE(fs::exists(dir / "t.html"));

  EXPECT_THAT(ErrorOf([&] { r.AddFigure("/abs/fig.png", ""); }), HasSubstr("relative"));
  EXPECT_THAT(ErrorOf([&] { r.AddTable(SmallTable()); }), HasSubstr("added twice"));
}

TEST(ReportTest, CheckReportScriptPassesAGoodPageAndFailsABrokenOne) {
  if (access("/usr/bin/chromium", X_OK) != 0) {
    GTEST_SKIP() << "no /usr/bin/chromium (install-deps installs it)";
  }
  core::testing::TempDir dir;
  WriteAssets(dir);
  const std::string page = dir / "index.html";
  DemoReport().Write(page);
  std::string out;
  EXPECT_EQ(CheckReport(page + " table1_demo", dir / "check.log", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("OK"));
  EXPECT_THAT(out, Not(HasSubstr("NOT performed"))) << "chromium did not decode H.264";

  // a table id the page lacks
  EXPECT_EQ(CheckReport(page + " table1_demo no_such_table", dir / "check.log", &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("no_such_table"));

  // an image deleted after the page was written
  fs::remove(dir / "figs/curve.png");
  EXPECT_EQ(CheckReport(page + " table1_demo", dir / "check.log", &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("figs/curve.png"));
  EXPECT_THAT(out, HasSubstr("image(s) did not load in Chromium"));
}

}  // namespace
}  // namespace fdb::bench
