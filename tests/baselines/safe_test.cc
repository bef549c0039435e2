#include "baselines/safe.h"

#include <gtest/gtest.h>

#include <cmath>

#include "nn/gradcheck.h"
#include "tests/baselines/test_data.h"

namespace fdb::baselines {
namespace {

// Three windows with logits (0, ln 3, -ln 3): p = (0.5, 0.75, 0.25), s = (0.5, 1.25, 1.5).
std::vector<Eigen::VectorXd> ThreeSteps() {
  Eigen::VectorXd z(3);
  z << 0.0, std::log(3.0), -std::log(3.0);
  return {z, z};
}
const std::vector<bool> kFailed = {true, false};  // one failure, one success
constexpr double kWs = 2.0, kWf = 3.0;

TEST(SafeLoss, MlpValueOnAThreeStepExample) {
  // failure: sum_t (t - s_t) = 0.5 + 0.75 + 1.5 = 2.75; success: sum_t s_t = 3.25; Z = 6
  EXPECT_NEAR(SafeMlpLoss(ThreeSteps(), kFailed, kWs, kWf, nullptr), (kWf * 2.75 + kWs * 3.25) / 6, 1e-12);
}

TEST(SafeLoss, LstmValueOnAThreeStepExample) {
  // failure: -log p summed = ln 2 + ln 4/3 + ln 4; success: -log(1 - p) = ln 2 + ln 4 + ln 4/3
  const double each = std::log(32.0 / 3.0);
  EXPECT_NEAR(SafeLstmLoss(ThreeSteps(), kFailed, kWs, kWf, nullptr), (kWf + kWs) * each / 6, 1e-12);
}

// dL/dz against central differences in double
template <class F>
void CheckLogitGradient(F loss) {
  std::vector<Eigen::VectorXd> z = ThreeSteps(), dz;
  loss(z, &dz);
  for (size_t i = 0; i < z.size(); ++i)
    for (int t = 0; t < 3; ++t) {
      const double h = 1e-6;
      auto zp = z, zm = z;
      zp[i][t] += h;
      zm[i][t] -= h;
      const double fd = (loss(zp, nullptr) - loss(zm, nullptr)) / (2 * h);
      EXPECT_NEAR(dz[i][t], fd, 1e-7) << "episode " << i << " step " << t;
    }
}

TEST(SafeLoss, MlpGradientMatchesFiniteDifferences) {
  CheckLogitGradient([](const std::vector<Eigen::VectorXd>& z, std::vector<Eigen::VectorXd>* dz) {
    return SafeMlpLoss(z, kFailed, kWs, kWf, dz);
  });
}

TEST(SafeLoss, LstmGradientMatchesFiniteDifferences) {
  CheckLogitGradient([](const std::vector<Eigen::VectorXd>& z, std::vector<Eigen::VectorXd>* dz) {
    return SafeLstmLoss(z, kFailed, kWs, kWf, dz);
  });
}

TEST(SafeLoss, InverseClassWeights) {
  const auto [ws, wf] = InverseClassWeights(7, 3);  // freq = (n + 1) / N
  EXPECT_DOUBLE_EQ(ws, 10.0 / 8.0);
  EXPECT_DOUBLE_EQ(wf, 10.0 / 4.0);
}

// the whole network's gradient (loss + L2 on weights) against finite differences
void CheckNetworkGradient(SafeBase& net) {
  SafeConfig c;
  core::Rng rng(1, "test-safe");
  net.Build(4, rng);
  net.SetClassWeights(kWs, kWf);
  nn::Mat a = nn::Mat::Random(4, 3), b = nn::Mat::Random(4, 5);
  const std::vector<const nn::Mat*> x = {&a, &b};
  const std::vector<bool> failed = {true, false};
  std::vector<float> grad(net.params().size(), 0.f);
  net.BatchLoss(x, failed, grad.data());
  const std::vector<float> p0(net.params().begin(), net.params().end());
  auto loss = [&](const std::vector<float>& p) {
    std::copy(p.begin(), p.end(), net.params().begin());
    return net.BatchLoss(x, failed, nullptr);
  };
  const nn::GradCheckResult r = nn::CheckGradient(loss, p0, grad, 200, 1e-2f);
  EXPECT_LT(r.rel_error, 2e-2) << net.Name() << " max abs " << r.max_abs_error;
}

TEST(SafeNetworks, MlpGradientMatchesFiniteDifferences) {
  SafeConfig c;
  c.hidden = 6;
  c.l2 = 0.1f;
  SafeMlp m(c);
  CheckNetworkGradient(m);
}

TEST(SafeNetworks, LstmGradientMatchesFiniteDifferences) {
  SafeConfig c;
  c.hidden = 5;
  c.l2 = 0.1f;
  SafeLstm m(c);
  CheckNetworkGradient(m);
}

TEST(SafeNetworks, TrainingSeparatesTheClasses) {
  auto eps = testing::TinyData(20, 6, 11, false);
  SafeConfig c;
  c.hidden = 16;
  c.epochs = 60;
  c.batch_size = 8;
  c.lr = 5e-3f;
  detector::FitOptions o;
  o.window = 2;
  SafeMlp mlp(c);
  mlp.Fit(testing::Ptrs(eps), o);
  SafeLstm lstm(c);
  lstm.Fit(testing::Ptrs(eps), o);
  EXPECT_LT(mlp.losses().back(), mlp.losses().front());
  EXPECT_LT(lstm.losses().back(), lstm.losses().front());
  // SAFE-MLP's cumulative score is non-decreasing and bounded by t
  const std::vector<float> s = mlp.Score(eps[0]);
  for (size_t t = 0; t < s.size(); ++t) {
    EXPECT_LE(s[t], float(t + 1) + 1e-5f);
    if (t > 0) {
      EXPECT_GE(s[t], s[t - 1]);
    }
  }
}

}  // namespace
}  // namespace fdb::baselines
