// The latent visualisation's PCA (bench/latent.h): known principal axes, the labelling of steps
// before and after a failure onset, subsampling, bad inputs and the figure itself.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "bench/latent.h"
#include "core/error.h"
#include "core/random.h"

namespace fdb::bench {
namespace {

// T steps in 3-D: a large spread along u = (0.6, 0.8, 0), a small one along (0, 0, 1)
core::Episode Line(int id, int T, bool success, std::optional<int> onset, uint64_t seed) {
  core::Episode e;
  e.id = id;
  e.length = T;
  e.success = success;
  e.onset_step = onset;
  e.embeddings.resize(T, 3);
  core::Rng rng(seed, "latent-test");
  for (int t = 0; t < T; ++t) {
    const double a = 10 * rng.Normal(), b = 0.5 * rng.Normal();
    e.embeddings(t, 0) = float(1 + 0.6 * a);
    e.embeddings(t, 1) = float(-2 + 0.8 * a);
    e.embeddings(t, 2) = float(3 + b);
  }
  return e;
}

TEST(Latent, PcaFindsTheLeadingAxesAndLabelsStepsByOnset) {
  const core::Episode ok = Line(0, 40, true, std::nullopt, 1), bad = Line(1, 30, false, 12, 2),
                      unknown = Line(2, 20, false, std::nullopt, 3);
  const LatentProjection p = ProjectLatents({&ok, &bad, &unknown});
  ASSERT_EQ(p.points.size(), 90u);
  // the leading axis is u (signed so its largest loading, 0.8, is positive): x = (e - mean) . u
  double mean[3] = {0, 0, 0};
  for (const core::Episode* e : {&ok, &bad, &unknown})
    for (int t = 0; t < e->length; ++t)
      for (int j = 0; j < 3; ++j) mean[j] += e->embeddings(t, j) / 90.0;
  size_t i = 0;
  for (const core::Episode* e : {&ok, &bad, &unknown}) {
    for (int t = 0; t < e->length; ++t, ++i) {
      const double x = 0.6 * (e->embeddings(t, 0) - mean[0]) + 0.8 * (e->embeddings(t, 1) - mean[1]);
      EXPECT_NEAR(p.points[i].x, x, 1e-3 * std::max(1.0, std::abs(x)));
      EXPECT_NEAR(std::abs(p.points[i].y), std::abs(e->embeddings(t, 2) - mean[2]), 0.05);
      EXPECT_EQ(p.points[i].success_episode, e->success);
      // before the onset a failed episode's step is nominal; without an onset every step fails
      EXPECT_EQ(p.points[i].after_onset, !e->success && (!e->onset_step || t >= *e->onset_step)) << i;
    }
  }
  EXPECT_GT(p.explained[0], 0.99);
  EXPECT_LT(p.explained[1], 0.01);
  EXPECT_GT(p.explained[1], 0.0);
  // subsampling: every 3rd step of each episode for about 30 points
  const LatentProjection q = ProjectLatents({&ok, &bad, &unknown}, 30);
  EXPECT_EQ(q.points.size(), 14u + 10u + 7u);
  // the figure: one PNG that decodes
  const std::string png = testing::TempDir() + "/latent_test.png";
  std::filesystem::remove(png);
  WriteLatentFigure(p, "latent test", png);
  const cv::Mat img = cv::imread(png);
  EXPECT_EQ(img.cols, 1200);
  EXPECT_EQ(img.rows, 520);
}

TEST(Latent, BadInputsAreErrors) {
  EXPECT_THROW(ProjectLatents({}), Error);
  core::Episode a = Line(0, 5, true, std::nullopt, 1), b = Line(1, 5, false, 2, 2);
  b.embeddings.conservativeResize(5, 2);
  EXPECT_THROW(ProjectLatents({&a, &b}), Error);
  core::Episode c = Line(2, 5, true, std::nullopt, 3);
  c.embeddings(3, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ProjectLatents({&a, &c}), Error);
  core::Episode narrow = Line(3, 5, true, std::nullopt, 4);
  narrow.embeddings.conservativeResize(5, 1);
  EXPECT_THROW(ProjectLatents({&narrow}), Error);
}

}  // namespace
}  // namespace fdb::bench
