#include "baselines/token.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fdb::baselines {
namespace {

core::Episode HandEpisode() {
  core::Episode e;
  e.id = 4;
  e.length = 3;
  e.embeddings = core::MatrixF::Zero(3, 2);
  core::MatrixF p(3, 3), h(3, 3);
  p << 0.5f, 0.25f, 1.0f,  //
      1.0f, 1.0f, 1.0f,    //
      0.125f, 0.5f, 0.5f;
  h << 0.1f, 0.7f, 0.4f,  //
      0.0f, 0.0f, 0.3f,   //
      1.0f, 2.0f, 3.0f;
  e.token_prob = p;
  e.token_entropy = h;
  return e;
}

TEST(Token, HandExample) {
  const core::Episode e = HandEpisode();
  const double l2 = std::log(2.0);
  auto per = [&](TokenStat s) { return TokenPerStep(e, s, "t"); };
  // step 0: NLL (ln 2, ln 4, 0); step 1: zeros; step 2: (ln 8, ln 2, ln 2)
  const auto mx = per(TokenStat::kMaxNll), mn = per(TokenStat::kMeanNll);
  EXPECT_NEAR(mx[0], 2 * l2, 1e-6);
  EXPECT_NEAR(mn[0], l2, 1e-6);
  EXPECT_NEAR(mx[1], 0.0, 1e-12);
  EXPECT_NEAR(mx[2], 3 * l2, 1e-6);
  EXPECT_NEAR(mn[2], 5 * l2 / 3, 1e-6);
  const auto ex = per(TokenStat::kMaxEntropy), en = per(TokenStat::kMeanEntropy);
  EXPECT_NEAR(ex[0], 0.7, 1e-6);
  EXPECT_NEAR(en[0], 0.4, 1e-6);
  EXPECT_NEAR(ex[2], 3.0, 1e-6);
  EXPECT_NEAR(en[2], 2.0, 1e-6);
  // windows of 2 steps: means over the window's steps
  TokenScorer s(TokenStat::kMeanEntropy);
  detector::FitOptions o;
  o.window = 2;
  s.Fit({&e}, o);
  const std::vector<float> w = s.Score(e);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0], (0.4 + 0.1) / 2, 1e-6);
  EXPECT_NEAR(w[1], 2.0, 1e-6);
}

TEST(Token, BadStatisticsNameTheProblem) {
  core::Episode e = HandEpisode();
  e.token_prob->coeffRef(1, 1) = 1.5f;
  try {
    TokenPerStep(e, TokenStat::kMaxNll, "max-nll");
    FAIL();
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("outside [0, 1]"), std::string::npos) << err.what();
  }
  core::Episode none = HandEpisode();
  none.token_entropy.reset();
  TokenScorer s(TokenStat::kMaxEntropy);
  EXPECT_THROW(s.Fit({&none}, detector::FitOptions{}), Error);
  core::Episode rows = HandEpisode();
  rows.embeddings = core::MatrixF::Zero(4, 2);
  EXPECT_THROW(TokenPerStep(rows, TokenStat::kMeanNll, "mean-nll"), Error);
}

}  // namespace
}  // namespace fdb::baselines
