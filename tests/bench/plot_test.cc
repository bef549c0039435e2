#include "bench/plot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "sim/video.h"
#include "tests/core/test_util.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using core::testing::ErrorOf;

#define SKIP_WITHOUT_GNUPLOT() \
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot with pngcairo not installed (install-deps)"

// a score curve with a mean ± sd band, a threshold and an alarm line
LinePlot ScoreCurve() {
  LinePlot p;
  p.title = "Failure score (episode 3)";
  p.xlabel = "step";
  p.ylabel = "score";
  Series s;
  s.label = "ours_mean";  // underscores must not turn into subscripts
  for (int i = 0; i < 50; ++i) {
    const double y = 0.5 + 0.4 * std::sin(i / 8.0);
    s.x.push_back(i);
    s.y.push_back(y);
    s.lo.push_back(y - 0.1);
    s.hi.push_back(y + 0.1);
  }
  Series thr;
  thr.label = "threshold";
  thr.x = {0, 49};
  thr.y = {0.8, 0.8};
  thr.dashed = true;
  thr.color = "#d62728";
  Series pts;
  pts.label = "events";
  pts.x = {5, 20, 35};
  pts.y = {0.2, NAN, 0.6};  // a missing y is a gap, not an error
  pts.style = "points";
  p.series = {s, thr, pts};
  p.vlines = {{30, "alarm", "#555555"}};
  p.yrange = std::make_pair(0.0, 1.0);
  return p;
}

// The PNG decodes to the expected size and is not one flat colour.
void ExpectImage(const std::string& png, int width, int height) {
  ASSERT_TRUE(fs::exists(png)) << png;
  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << png;
  EXPECT_EQ(img.cols, width) << png;
  if (height > 0) {
    EXPECT_EQ(img.rows, height) << png;
  }
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0] + sd[1] + sd[2], 1.0) << png << " is blank";
}

void ExpectNoTemporaries(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_NE(e.path().filename().string().rfind(".tmp", 0), 0u) << "left behind: " << e.path();
  }
}

// a small H.264 video whose frames change colour over time
std::string WriteTestVideo(const std::string& path, int frames) {
  sim::VideoWriter w(path, 64, 48, 10.0);
  for (int f = 0; f < frames; ++f) {
    sim::Image img;
    img.width = 64;
    img.height = 48;
    img.rgb.resize(64 * 48 * 3);
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        uint8_t* p = img.rgb.data() + 3 * (y * 64 + x);
        p[0] = static_cast<uint8_t>(20 * f);
        p[1] = static_cast<uint8_t>(4 * x);
        p[2] = static_cast<uint8_t>(5 * y);
      }
    }
    w.Write(img);
  }
  w.Close();
  return path;
}

TEST(PlotTest, LinePlotWithBandAndVLine) {
  SKIP_WITHOUT_GNUPLOT();
  core::testing::TempDir dir;
  const std::string png = dir / "figs/curve.png";
  WritePlot(ScoreCurve(), png, 800, 500);
  ExpectImage(png, 800, 500);
  ExpectNoTemporaries(dir / "figs");
}

TEST(PlotTest, TwoByTwoFigure) {
  SKIP_WITHOUT_GNUPLOT();
  core::testing::TempDir dir;
  Figure f;
  f.title = "Four panels";
  f.columns = 2;
  f.width = 1000;
  f.height = 700;
  for (int i = 0; i < 4; ++i) {
    LinePlot p = ScoreCurve();
    p.title = "panel " + std::to_string(i);
    p.legend = i == 0;
    if (i == 3) p.series[0].style = "steps";
    if (i == 2) p.xrange = std::make_pair(10.0, 40.0);
    if (i == 1) {  // nothing to draw, said in the panel: drawn on [0, 1] axes, not an error
      p.series.clear();
      p.vlines.clear();
      p.yrange.reset();
      p.note = "bACC undefined: the episodes are all failures";
    }
    f.panels.push_back(p);
  }
  const std::string png = dir / "grid.png";
  WriteFigure(f, png);
  ExpectImage(png, 1000, 700);
}

TEST(PlotTest, Heatmap) {
  SKIP_WITHOUT_GNUPLOT();
  core::testing::TempDir dir;
  Heatmap h;
  h.title = "bACC by task and policy";
  h.xlabel = "policy";
  h.ylabel = "task";
  h.xticks = {"openvla", "pi0", "pi0_fast"};
  h.yticks = {"stack cubes", "open drawer"};
  h.values = {{71.2, 55.0, NAN}, {40.5, 80.1, 66.6}};
  const std::string png = dir / "heat.png";
  WriteHeatmap(h, png);
  ExpectImage(png, 640, 520);
}

TEST(PlotTest, EpisodeStrip) {
  SKIP_WITHOUT_GNUPLOT();
  core::testing::TempDir dir;
  const std::string video = WriteTestVideo(dir / "ep.mp4", 12);
  const std::string png = dir / "strip.png";
  // the last request is past the end and gets the last frame
  WriteEpisodeStrip(ScoreCurve(),
                    {{video, 0, "start"}, {video, 6, "alarm at step 6"}, {video, 999, "end"}},
                    png, 600);
  ExpectImage(png, 600, 0);
  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  EXPECT_GT(img.rows, 600 * 2 / 5 + 100);  // curve on top, frames below
  ExpectNoTemporaries(dir.path());

  // a missing video names itself and the output, and leaves nothing
  const std::string bad = dir / "bad_strip.png";
  const std::string msg =
      ErrorOf([&] { WriteEpisodeStrip(ScoreCurve(), {{dir / "nope.mp4", 0, ""}}, bad); });
  EXPECT_THAT(msg, HasSubstr("nope.mp4"));
  EXPECT_THAT(msg, HasSubstr(bad));
  EXPECT_FALSE(fs::exists(bad));
}

TEST(PlotTest, BadInputsThrowAndLeaveNothing) {
  core::testing::TempDir dir;
  const std::string png = dir / "out.png";
  auto expect_error = [&](const std::function<void()>& fn, const std::string& what) {
    const std::string msg = ErrorOf(fn);
    EXPECT_THAT(msg, HasSubstr(png)) << what;
    EXPECT_THAT(msg, HasSubstr(what));
    EXPECT_FALSE(fs::exists(png)) << what;
  };

  LinePlot p = ScoreCurve();
  p.series[0].y.pop_back();
  expect_error([&] { WritePlot(p, png); }, "50 x but 49 y values");
  p = ScoreCurve();
  p.series[1].x[1] = INFINITY;
  expect_error([&] { WritePlot(p, png); }, "non-finite x");
  p = ScoreCurve();
  p.series[0].hi.pop_back();
  expect_error([&] { WritePlot(p, png); }, "band");
  p = ScoreCurve();
  p.series.clear();  // and no note saying why
  expect_error([&] { WritePlot(p, png); }, "no series");
  p = ScoreCurve();
  for (double& y : p.series[0].y) y = NAN;  // gaps only
  expect_error([&] { WritePlot(p, png); }, "\"ours_mean\" has no finite y");
  p = ScoreCurve();
  p.series[0].style = "bars";
  expect_error([&] { WritePlot(p, png); }, "unknown style");
  p = ScoreCurve();
  p.yrange = std::make_pair(1.0, 0.0);
  expect_error([&] { WritePlot(p, png); }, "yrange");
  expect_error([&] { WriteFigure(Figure{}, png); }, "no panels");
  expect_error([&] { WriteEpisodeStrip(ScoreCurve(), {}, png); }, "no frames");

  Heatmap h;
  h.values = {{1, 2}, {3}};
  expect_error([&] { WriteHeatmap(h, png); }, "row 1 has 1 values");
  h.values = {{1, 2}, {3, 4}};
  h.xticks = {"a"};
  expect_error([&] { WriteHeatmap(h, png); }, "1 x tick labels for 2 columns");
  h.xticks.clear();
  h.values = {{NAN}};
  expect_error([&] { WriteHeatmap(h, png); }, "no finite values");

  // gnuplot itself rejects the colour: its message comes back, nothing is published
  if (GnuplotAvailable()) {
    p = ScoreCurve();
    p.series[0].color = "nosuchcolour";
    expect_error([&] { WritePlot(p, png); }, "gnuplot failed");
    expect_error([&] { WritePlot(p, png); }, "nosuchcolour");
  }
  ExpectNoTemporaries(dir.path());
}

}  // namespace
}  // namespace fdb::bench
