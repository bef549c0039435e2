// The action heads and the action codec: finite-difference gradients of both heads' losses
// (parameters and the conditioning h), the categorical head's decoding (probabilities,
// greedy = argmax, seeded sampling, autoregressive causality), the flow head's time
// distribution and a trained flow reproducing a known 1-D mixture; the tokenizer and the
// percentile normaliser with its JSON form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/random.h"
#include "nn/action_codec.h"
#include "nn/adamw.h"
#include "nn/gradcheck.h"
#include "nn/heads.h"
#include "nn/threads.h"
#include "tests/nn/test_util.h"

namespace fdb::nn {
namespace {

using testutil::kTol;

Mat HeadsMat(int r, int c, uint64_t seed, float scale = 1.f) {
  return testutil::RandomMat(r, c, seed, scale, "heads-test-mat");
}

std::vector<float> ToVector(const Mat& m) { return std::vector<float>(m.data(), m.data() + m.size()); }

// ------------------------------------------------------------------------------------------
// CategoricalHead

struct CatFixture {
  CategoricalHeadConfig cfg;
  CategoricalHead head;
  ParamLayout layout;
  std::vector<float> p;
  explicit CatFixture(CategoricalHeadConfig c, uint64_t seed = 5) : cfg(c), head(c) {
    head.Register(layout, "cat");
    p.assign(size_t(layout.size()), 0.f);
    core::Rng rng(seed, "init");
    head.Init(p.data(), rng);
  }
};

CategoricalHeadConfig TinyCat() {
  CategoricalHeadConfig c;
  c.in_dim = 4;
  c.width = 8;
  c.tokens = 3;
  c.bins = 5;
  return c;
}

std::vector<int32_t> RandomTokens(int n, int bins, uint64_t seed) {
  core::Rng rng(seed, "tokens");
  std::vector<int32_t> t(static_cast<size_t>(n));
  for (auto& x : t) x = rng.UniformInt(0, bins - 1);
  return t;
}

std::vector<double> Softmax(const Mat& logits, int64_t col) {
  const auto l = logits.col(col);
  const double mx = l.maxCoeff();
  std::vector<double> q(size_t(l.size()));
  double z = 0;
  for (int64_t v = 0; v < l.size(); ++v) z += q[size_t(v)] = std::exp(double(l(v)) - mx);
  for (auto& x : q) x /= z;
  return q;
}

TEST(CategoricalHeadTest, LossGradientMatchesFiniteDifferences) {
  CatFixture f(TinyCat());
  const int B = 3;
  const Mat h = HeadsMat(f.cfg.in_dim, B, 1);
  const auto targets = RandomTokens(B * f.cfg.tokens, f.cfg.bins, 2);
  CategoricalHead::Cache cache;
  std::vector<float> grad(f.p.size(), 0.f);
  Mat dh;
  const double loss = f.head.Loss(f.p.data(), h, targets, cache, grad.data(), &dh);
  EXPECT_GT(loss, 0.0);
  EXPECT_NEAR(f.head.Loss(f.p.data(), h, targets, cache, nullptr, nullptr), loss, 1e-12);
  auto loss_p = [&](const std::vector<float>& q) {
    CategoricalHead::Cache c;
    return f.head.Loss(q.data(), h, targets, c, nullptr, nullptr);
  };
  const auto rp = CheckGradient(loss_p, f.p, grad, int(f.p.size()));
  EXPECT_LT(rp.rel_error, kTol) << "max abs " << rp.max_abs_error;
  // every parameter block gets a gradient (a dropped term would leave one at zero)
  for (const auto& s : f.layout.slots()) {
    double n = 0;
    for (int64_t i = 0; i < s.size(); ++i) n += std::abs(grad[size_t(s.offset + i)]);
    EXPECT_GT(n, 0.0) << s.name;
  }
  // a wrong gradient fails the check
  auto bad = grad;
  for (size_t i = 0; i < bad.size(); i += 7) bad[i] *= 1.3f;
  EXPECT_GT(CheckGradient(loss_p, f.p, bad, int(f.p.size())).rel_error, kTol);
  auto loss_h = [&](const std::vector<float>& v) {
    CategoricalHead::Cache c;
    return f.head.Loss(f.p.data(), CMapMat(v.data(), h.rows(), h.cols()), targets, c, nullptr, nullptr);
  };
  ASSERT_EQ(dh.rows(), h.rows());
  ASSERT_EQ(dh.cols(), h.cols());
  const auto rh = CheckGradient(loss_h, ToVector(h), ToVector(dh), int(h.size()));
  EXPECT_LT(rh.rel_error, kTol) << "max abs " << rh.max_abs_error;
}

TEST(CategoricalHeadTest, GradientAccumulates) {
  CatFixture f(TinyCat());
  const Mat h = HeadsMat(f.cfg.in_dim, 2, 3);
  const auto targets = RandomTokens(2 * f.cfg.tokens, f.cfg.bins, 4);
  CategoricalHead::Cache cache;
  std::vector<float> g1(f.p.size(), 0.f), g2(f.p.size(), 0.f);
  f.head.Loss(f.p.data(), h, targets, cache, g1.data(), nullptr);
  f.head.Loss(f.p.data(), h, targets, cache, g2.data(), nullptr);
  f.head.Loss(f.p.data(), h, targets, cache, g2.data(), nullptr);
  for (size_t i = 0; i < g1.size(); ++i) EXPECT_NEAR(g2[i], 2 * g1[i], 1e-6f + 1e-5f * std::abs(g1[i]));
}

TEST(CategoricalHeadTest, DecodedProbabilitiesEntropyAndStatesMatchTheTeacherForcedDistribution) {
  CatFixture f(TinyCat());
  const int B = 6;
  const Mat h = HeadsMat(f.cfg.in_dim, B, 5, 2.f);
  CategoricalHead::Cache cache;
  for (float temperature : {0.f, 1.f, 2.f}) {
    CategoricalHead::Decoded d;
    core::Rng rng(9, "decode");
    f.head.Decode(f.p.data(), h, temperature, &rng, cache, &d);
    ASSERT_EQ(d.tokens.size(), size_t(B * f.cfg.tokens));
    Mat logits, states;
    f.head.Logits(f.p.data(), h, d.tokens, cache, logits, &states);
    ASSERT_EQ(logits.rows(), f.cfg.bins);
    EXPECT_LT((states - d.states).cwiseAbs().maxCoeff(), 1e-5f) << temperature;
    for (int64_t c = 0; c < logits.cols(); ++c) {
      const auto q = Softmax(logits, c);
      double sum = 0, ent = 0;
      for (double x : q) sum += x, ent -= x > 0 ? x * std::log(x) : 0;
      EXPECT_NEAR(sum, 1.0, 1e-9);
      EXPECT_NEAR(d.prob[size_t(c)], q[size_t(d.tokens[size_t(c)])], 1e-5) << temperature;
      EXPECT_NEAR(d.entropy[size_t(c)], ent, 1e-5) << temperature;
      EXPECT_GT(d.prob[size_t(c)], 0.f);
      EXPECT_LE(d.entropy[size_t(c)], std::log(double(f.cfg.bins)) + 1e-5);
    }
  }
}

TEST(CategoricalHeadTest, GreedyIsTheArgmaxOfTheTeacherForcedLogits) {
  CatFixture f(TinyCat());
  const int B = 8;
  const Mat h = HeadsMat(f.cfg.in_dim, B, 6, 3.f);
  CategoricalHead::Cache cache;
  CategoricalHead::Decoded d;
  f.head.Decode(f.p.data(), h, 0.f, nullptr, cache, &d);
  Mat logits;
  f.head.Logits(f.p.data(), h, d.tokens, cache, logits, nullptr);
  for (int64_t c = 0; c < logits.cols(); ++c) {
    Eigen::Index best;
    logits.col(c).maxCoeff(&best);
    EXPECT_EQ(d.tokens[size_t(c)], int32_t(best)) << c;
  }
  // ties go to the lowest index: with every weight zero all logits are equal
  std::vector<float> zero(f.p.size(), 0.f);
  f.head.Decode(zero.data(), h, 0.f, nullptr, cache, &d);
  for (int32_t t : d.tokens) EXPECT_EQ(t, 0);
  for (float pr : d.prob) EXPECT_NEAR(pr, 1.f / float(f.cfg.bins), 1e-6f);
}

TEST(CategoricalHeadTest, SamplingIsDeterministicForASeedAndFollowsTheTemperature) {
  CatFixture f(TinyCat());
  const int B = 4000;
  const Mat h = HeadsMat(f.cfg.in_dim, 1, 7).replicate(1, B);  // one state, many draws
  CategoricalHead::Cache cache;
  CategoricalHead::Decoded a, b, c;
  core::Rng r1(11, "sample"), r2(11, "sample"), r3(12, "sample");
  f.head.Decode(f.p.data(), h, 1.5f, &r1, cache, &a);
  f.head.Decode(f.p.data(), h, 1.5f, &r2, cache, &b);
  f.head.Decode(f.p.data(), h, 1.5f, &r3, cache, &c);
  EXPECT_EQ(a.tokens, b.tokens);
  EXPECT_EQ(a.prob, b.prob);
  EXPECT_NE(a.tokens, c.tokens);
  // token 0's frequencies follow softmax(logits / T) (standard error < 0.008 at 4000 draws)
  Mat logits;
  f.head.Logits(f.p.data(), h.leftCols(1), std::vector<int32_t>(size_t(f.cfg.tokens), 0), cache, logits,
                nullptr);
  const auto q = Softmax(logits / 1.5f, 0);
  for (int v = 0; v < f.cfg.bins; ++v) {
    int n = 0;
    for (int s = 0; s < B; ++s) n += a.tokens[size_t(s * f.cfg.tokens)] == v;
    EXPECT_NEAR(double(n) / B, q[size_t(v)], 0.03) << v;
  }
  // a vanishing temperature is greedy
  CategoricalHead::Decoded g, cold;
  f.head.Decode(f.p.data(), h.leftCols(50), 0.f, nullptr, cache, &g);
  core::Rng r4(13, "sample");
  f.head.Decode(f.p.data(), h.leftCols(50), 1e-4f, &r4, cache, &cold);
  EXPECT_EQ(g.tokens, cold.tokens);
}

TEST(CategoricalHeadTest, TokenStatesAreCausal) {
  CatFixture f(TinyCat());
  const int K = f.cfg.tokens;
  const Mat h = HeadsMat(f.cfg.in_dim, 1, 8);
  CategoricalHead::Cache cache;
  const std::vector<int32_t> base = {1, 3, 2};
  Mat l0, s0;
  f.head.Logits(f.p.data(), h, base, cache, l0, &s0);
  for (int changed = 0; changed < K; ++changed) {
    auto tok = base;
    tok[size_t(changed)] = (tok[size_t(changed)] + 2) % f.cfg.bins;
    Mat l1, s1;
    f.head.Logits(f.p.data(), h, tok, cache, l1, &s1);
    for (int i = 0; i < K; ++i) {
      const float diff = (s1.col(i) - s0.col(i)).cwiseAbs().maxCoeff();
      if (i <= changed) EXPECT_EQ(diff, 0.f) << "state " << i << " moved with token " << changed;
      else EXPECT_GT(diff, 1e-4f) << "state " << i << " ignores token " << changed;
    }
  }
}

// ------------------------------------------------------------------------------------------
// FlowHead

struct FlowFixture {
  FlowHeadConfig cfg;
  FlowHead head;
  ParamLayout layout;
  std::vector<float> p;
  explicit FlowFixture(FlowHeadConfig c, uint64_t seed = 5) : cfg(c), head(c) {
    head.Register(layout, "flow");
    p.assign(size_t(layout.size()), 0.f);
    core::Rng rng(seed, "init");
    head.Init(p.data(), rng);
  }
};

FlowHeadConfig TinyFlow(bool tokens = false) {
  FlowHeadConfig c;
  c.in_dim = 3;
  c.horizon = tokens ? 3 : 2;
  c.action_dim = 2;
  c.width = 8;
  c.layers = 3;
  c.time_dim = 4;
  c.tokens = tokens;
  return c;
}

// the tokens network starts with no mixing between steps; a gradient check needs some
struct TokensFixture : FlowFixture {
  TokensFixture() : FlowFixture(TinyFlow(true)) {
    const Mat jitter = HeadsMat(int(p.size()), 1, 31, 0.2f);
    for (size_t i = 0; i < p.size(); ++i) p[i] += jitter(int64_t(i), 0);
  }
};

void CheckFlowGradients(FlowFixture& f) {
  const int B = 3, C = f.head.chunk_size();
  const Mat h = HeadsMat(f.cfg.in_dim, B, 21);
  const Mat a = HeadsMat(C, B, 22);
  const Mat eps = HeadsMat(C, B, 23);
  Vec t(B);
  t << 0.9f, 0.35f, 0.05f;
  FlowHead::Cache cache;
  std::vector<float> grad(f.p.size(), 0.f);
  Mat dh;
  const double loss = f.head.LossGiven(f.p.data(), h, a, eps, t, cache, grad.data(), &dh);
  EXPECT_GT(loss, 0.0);
  auto loss_p = [&](const std::vector<float>& q) {
    FlowHead::Cache c;
    return f.head.LossGiven(q.data(), h, a, eps, t, c, nullptr, nullptr);
  };
  const auto rp = CheckGradient(loss_p, f.p, grad, int(f.p.size()));
  EXPECT_LT(rp.rel_error, kTol) << "max abs " << rp.max_abs_error;
  for (const auto& s : f.layout.slots()) {
    double n = 0;
    for (int64_t i = 0; i < s.size(); ++i) n += std::abs(grad[size_t(s.offset + i)]);
    EXPECT_GT(n, 0.0) << s.name;
  }
  auto bad = grad;
  for (size_t i = 0; i < bad.size(); i += 7) bad[i] *= 1.3f;
  EXPECT_GT(CheckGradient(loss_p, f.p, bad, int(f.p.size())).rel_error, kTol);
  auto loss_h = [&](const std::vector<float>& v) {
    FlowHead::Cache c;
    return f.head.LossGiven(f.p.data(), CMapMat(v.data(), h.rows(), h.cols()), a, eps, t, c, nullptr, nullptr);
  };
  ASSERT_EQ(dh.rows(), h.rows());
  ASSERT_EQ(dh.cols(), h.cols());
  const auto rh = CheckGradient(loss_h, ToVector(h), ToVector(dh), int(h.size()));
  EXPECT_LT(rh.rel_error, kTol) << "max abs " << rh.max_abs_error;
}

TEST(FlowHeadTest, LossGradientMatchesFiniteDifferences) {
  FlowFixture f(TinyFlow());
  CheckFlowGradients(f);
}

TEST(FlowHeadTest, TokensLossGradientMatchesFiniteDifferences) {
  TokensFixture f;
  CheckFlowGradients(f);
}

TEST(FlowHeadTest, LossDrawsTimeThenNoiseColumnByColumn) {
  FlowFixture f(TinyFlow());
  const int B = 4, C = f.head.chunk_size();
  const Mat h = HeadsMat(f.cfg.in_dim, B, 24);
  const Mat a = HeadsMat(C, B, 25);
  core::Rng rng(3, "flow-loss"), replay(3, "flow-loss");
  Mat eps(C, B);
  Vec t(B);
  for (int b = 0; b < B; ++b) {
    t(b) = FlowHead::SampleTime(replay);
    for (int k = 0; k < C; ++k) eps(k, b) = float(replay.Normal());
  }
  FlowHead::Cache c1, c2;
  std::vector<float> g1(f.p.size(), 0.f), g2(f.p.size(), 0.f);
  const double l1 = f.head.Loss(f.p.data(), h, a, rng, c1, g1.data(), nullptr);
  const double l2 = f.head.LossGiven(f.p.data(), h, a, eps, t, c2, g2.data(), nullptr);
  EXPECT_EQ(l1, l2);
  EXPECT_EQ(g1, g2);
}

TEST(FlowHeadTest, SampleTimeFollowsTheScaledBeta) {
  core::Rng rng(17, "time");
  const int n = 20000;
  double sum = 0;
  float lo = 2, hi = -1;
  for (int i = 0; i < n; ++i) {
    const float t = FlowHead::SampleTime(rng);
    sum += t;
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  EXPECT_NEAR(sum / n, 0.6 * 0.999 + 0.001, 0.01);
  EXPECT_GE(lo, 0.001f);
  EXPECT_LE(hi, 1.f);
}

void CheckBroadcastAndHidden(FlowFixture& f) {
  const int N = 5, C = f.head.chunk_size();
  const Mat h1 = HeadsMat(f.cfg.in_dim, 1, 26);
  const Mat noise = HeadsMat(C, N, 27);
  FlowHead::Cache cache;
  Mat a, b, ha, hb;
  f.head.Sample(f.p.data(), h1, noise, cache, a, &ha);
  f.head.Sample(f.p.data(), h1.replicate(1, N), noise, cache, b, &hb);
  ASSERT_EQ(a.rows(), C);
  ASSERT_EQ(a.cols(), N);
  ASSERT_EQ(ha.rows(), f.cfg.width);
  ASSERT_EQ(ha.cols(), N);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((ha - hb).cwiseAbs().maxCoeff(), 1e-6f);
  // column independence: sampling one column alone gives the same chunk
  Mat one;
  f.head.Sample(f.p.data(), h1, noise.col(3), cache, one, nullptr);
  EXPECT_LT((one.col(0) - a.col(3)).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_GT((a - noise).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(FlowHeadTest, SharedConditioningBroadcastsAndHiddenIsTheLastLayer) {
  FlowFixture f(TinyFlow());
  CheckBroadcastAndHidden(f);
}

TEST(FlowHeadTest, TokensSharedConditioningBroadcastsAndHiddenIsTheTokenMean) {
  TokensFixture f;
  CheckBroadcastAndHidden(f);
  // hidden = the last layer averaged over the chunk's tokens: the velocity's output map of
  // it is the mean over tokens of the last Euler step's velocities, so compare through one
  // Euler step (chunks = noise - v)
  FlowHeadConfig c1 = f.cfg;
  c1.euler_steps = 1;
  FlowHead one_step(c1);
  ParamLayout layout;
  one_step.Register(layout, "flow");
  const Mat h1 = HeadsMat(f.cfg.in_dim, 1, 32);
  const Mat noise = HeadsMat(one_step.chunk_size(), 2, 33);
  FlowHead::Cache cache;
  Mat x, hid;
  one_step.Sample(f.p.data(), h1, noise, cache, x, &hid);
  const int A = f.cfg.action_dim, H = f.cfg.horizon;
  const auto& sl = layout.slots();
  const Slot& wo = sl[sl.size() - 2];
  const Slot& bo = sl[sl.size() - 1];
  ASSERT_EQ(wo.rows, A);
  for (int n = 0; n < 2; ++n) {
    Vec mean_v = Vec::Zero(A);
    for (int k = 0; k < H; ++k) mean_v += (noise.col(n).segment(k * A, A) - x.col(n).segment(k * A, A)) / float(H);
    const Vec from_hidden = View(f.p.data(), wo) * hid.col(n) + ViewVec(f.p.data(), bo);
    EXPECT_LT((mean_v - from_hidden).cwiseAbs().maxCoeff(), 1e-5f) << n;
  }
}

struct MixtureStats {
  double weight = 0;  // share of samples above 0
  double mean[2] = {0, 0}, sd[2] = {0, 0};  // of the samples below / above 0
};

MixtureStats Stats(const Mat& x) {
  double cnt[2] = {0, 0}, sum[2] = {0, 0}, sq[2] = {0, 0};
  for (int64_t i = 0; i < x.cols(); ++i) {
    const int k = x(0, i) > 0;
    cnt[k] += 1;
    sum[k] += x(0, i);
    sq[k] += double(x(0, i)) * x(0, i);
  }
  MixtureStats s;
  s.weight = cnt[1] / double(x.cols());
  for (int k = 0; k < 2; ++k) {
    if (cnt[k] == 0) continue;
    s.mean[k] = sum[k] / cnt[k];
    s.sd[k] = std::sqrt(std::max(0.0, sq[k] / cnt[k] - s.mean[k] * s.mean[k]));
  }
  return s;
}

// Flow matching recovers a bimodal 1-D distribution 0.5 N(-1, 0.1^2) + 0.5 N(1, 0.1^2) from a
// constant h: 3,000 AdamW steps of 256 draws (lr 3e-3, then 7.5e-4 after 2/3, 1.5e-4 after
// 9/10), then 2,000 samples. Measured over init seeds 7-10 (conditioning at every layer,
// residual hidden layers): weights 0.485-0.494, means within 0.034 of +-1; standard deviations
// 0.120-0.141 with the default 10 Euler steps (the discretisation widens the narrow modes) and
// 0.099-0.111 with 50 steps.
TEST(FlowHeadTest, TrainedFlowReproducesATwoComponentMixture) {
  const int old_threads = SetThreads(1);
  FlowHeadConfig cfg;
  cfg.in_dim = 1;
  cfg.horizon = 1;
  cfg.action_dim = 1;
  cfg.width = 64;
  cfg.layers = 3;
  cfg.time_dim = 16;
  cfg.euler_steps = 10;
  FlowFixture f(cfg, 7);
  AdamWOptions opt;
  opt.lr = 3e-3f;
  opt.weight_decay = 0.f;
  auto adam = std::make_unique<AdamW>(int64_t(f.p.size()), opt);
  const int B = 256, steps = 3000;
  const Mat h = Mat::Ones(1, B);
  core::Rng data(1, "mixture"), noise(2, "flow-noise");
  Mat a(1, B);
  FlowHead::Cache cache;
  std::vector<float> grad(f.p.size());
  for (int s = 0; s < steps; ++s) {
    if (s == steps * 2 / 3 || s == steps * 9 / 10) {  // step decay, moments kept
      opt.lr *= s == steps * 2 / 3 ? 0.25f : 0.2f;
      auto next = std::make_unique<AdamW>(int64_t(f.p.size()), opt);
      next->Restore(adam->first_moment(), adam->second_moment(), adam->steps());
      adam = std::move(next);
    }
    for (int b = 0; b < B; ++b) a(0, b) = float((data.Bernoulli(0.5) ? 1.0 : -1.0) + 0.1 * data.Normal());
    std::fill(grad.begin(), grad.end(), 0.f);
    f.head.Loss(f.p.data(), h, a, noise, cache, grad.data(), nullptr);
    adam->Step(f.p.data(), grad.data());
  }
  const Mat z = HeadsMat(1, 2000, 99);
  for (int euler : {10, 50}) {
    FlowHeadConfig c2 = cfg;
    c2.euler_steps = euler;
    FlowHead head(c2);
    ParamLayout layout;
    head.Register(layout, "flow");
    Mat x;
    head.Sample(f.p.data(), Mat::Ones(1, 1), z, cache, x, nullptr);
    const MixtureStats s = Stats(x);
    std::printf("flow mixture, %d Euler steps: weight %.3f, means %.3f %.3f, sds %.3f %.3f\n", euler,
                s.weight, s.mean[0], s.mean[1], s.sd[0], s.sd[1]);
    const double sd_tol = euler == 10 ? 0.05 : 0.025;
    EXPECT_NEAR(s.weight, 0.5, 0.1) << euler;
    EXPECT_NEAR(s.mean[0], -1.0, 0.1) << euler;
    EXPECT_NEAR(s.mean[1], 1.0, 0.1) << euler;
    EXPECT_NEAR(s.sd[0], 0.1, sd_tol) << euler;
    EXPECT_NEAR(s.sd[1], 0.1, sd_tol) << euler;
  }
  SetThreads(old_threads);
}

// Why the tokens network exists: a deterministic chunk per context, H * A = 24 values through
// a width of 16. The MLP's first layer keeps 16 directions of the 24-D x_t, so its velocity
// cannot be the target (x_t - a) / t and its samples stay noisy in the lost directions; the
// tokens network sees each step's A values whole. Both train 1,500 AdamW steps of 64 draws.
TEST(FlowHeadTest, TokensFitAChunkWiderThanTheNetworkWhereTheMlpCannot) {
  const int old_threads = SetThreads(1);
  const int H = 12, A = 2, B = 64, contexts = 4, steps = 1500;
  auto target = [&](int ctx, int k, int j) {
    const double phase = 0.5 * k + 1.3 * ctx;
    return float(0.8 * (j == 0 ? std::sin(phase) : std::cos(phase)));
  };
  double err[2] = {0, 0};
  for (int tokens = 0; tokens < 2; ++tokens) {
    FlowHeadConfig cfg;
    cfg.in_dim = contexts;
    cfg.horizon = H;
    cfg.action_dim = A;
    cfg.width = 16;
    cfg.layers = 3;
    cfg.time_dim = 8;
    cfg.tokens = tokens == 1;
    FlowFixture f(cfg, 11);
    AdamWOptions opt;
    opt.lr = 3e-3f;
    opt.weight_decay = 0.f;
    AdamW adam(int64_t(f.p.size()), opt);
    core::Rng data(4, "chunk-contexts"), noise(5, "flow-noise");
    Mat h = Mat::Zero(contexts, B), a(H * A, B);
    FlowHead::Cache cache;
    std::vector<float> grad(f.p.size());
    for (int s = 0; s < steps; ++s) {
      h.setZero();
      for (int b = 0; b < B; ++b) {
        const int ctx = int(data.Uniform() * contexts) % contexts;
        h(ctx, b) = 1.f;
        for (int k = 0; k < H; ++k)
          for (int j = 0; j < A; ++j) a(k * A + j, b) = target(ctx, k, j);
      }
      std::fill(grad.begin(), grad.end(), 0.f);
      f.head.Loss(f.p.data(), h, a, noise, cache, grad.data(), nullptr);
      adam.Step(f.p.data(), grad.data());
    }
    double sum = 0;
    int count = 0;
    for (int ctx = 0; ctx < contexts; ++ctx) {
      Mat hc = Mat::Zero(contexts, 1);
      hc(ctx, 0) = 1.f;
      Mat x;
      f.head.Sample(f.p.data(), hc, HeadsMat(H * A, 50, 40 + uint64_t(ctx)), cache, x, nullptr);
      for (int n = 0; n < x.cols(); ++n)
        for (int k = 0; k < H; ++k)
          for (int j = 0; j < A; ++j, ++count) sum += std::abs(x(k * A + j, n) - target(ctx, k, j));
    }
    err[tokens] = sum / count;
  }
  std::printf("chunk of 24 through width 16: mean |sample - target| mlp %.4f, tokens %.4f\n", err[0], err[1]);
  EXPECT_LT(err[1], 0.05);
  EXPECT_GT(err[0], 2 * err[1]);
  SetThreads(old_threads);
}

// ------------------------------------------------------------------------------------------
// Action codec

TEST(ActionCodecTest, TokenizerRoundTripAndEdges) {
  for (int i = 0; i <= 20000; ++i) {
    const float x = -1.f + 2.f * float(i) / 20000.f;
    const int32_t t = Tokenize(x);
    ASSERT_GE(t, 0);
    ASSERT_LT(t, 256);
    EXPECT_LE(std::abs(Detokenize(t) - x), 1.f / 256.f + 1e-6f) << x;
  }
  EXPECT_EQ(Tokenize(-1.f), 0);
  EXPECT_EQ(Tokenize(1.f), 255);
  EXPECT_EQ(Tokenize(-7.f), 0);
  EXPECT_EQ(Tokenize(3.f), 255);
  EXPECT_EQ(Tokenize(0.f), 128);
  EXPECT_EQ(Tokenize(-1e-3f), 127);
  EXPECT_EQ(Tokenize(-1.f + 2.f / 256.f), 1);  // a bin's lower edge belongs to it
  for (int k = 0; k < 256; ++k) EXPECT_EQ(Tokenize(Detokenize(k)), k);
  EXPECT_FLOAT_EQ(Detokenize(0), -1.f + 1.f / 256.f);
  EXPECT_FLOAT_EQ(Detokenize(255), 1.f - 1.f / 256.f);
  EXPECT_EQ(Tokenize(0.99f, 8), 7);
  EXPECT_FLOAT_EQ(Detokenize(3, 8), -0.125f);
}

// three dimensions: 0..10 shuffled (q01 = 0.1, q99 = 9.9 by linear interpolation), an absolute
// gripper in [-1, 1], and a constant
ActionNormalizer FitExample() {
  const int n = 11, dim = 3;
  const int order[n] = {7, 2, 10, 0, 5, 3, 9, 1, 8, 6, 4};
  std::vector<float> x(size_t(n * dim));
  for (int i = 0; i < n; ++i) {
    x[size_t(i * dim)] = float(order[i]);
    x[size_t(i * dim + 1)] = i % 2 ? 1.f : -1.f;
    x[size_t(i * dim + 2)] = 3.f;
  }
  return ActionNormalizer::Fit(x.data(), n, dim, {false, true, false});
}

TEST(ActionCodecTest, NormalizerMapsThePercentilesToTheUnitRange) {
  const auto nz = FitExample();
  ASSERT_EQ(nz.dim(), 3);
  EXPECT_NEAR(nz.low()[0], 0.1f, 1e-6f);
  EXPECT_NEAR(nz.high()[0], 9.9f, 1e-6f);
  EXPECT_EQ(nz.low()[2], 3.f);
  EXPECT_EQ(nz.high()[2], 3.f);
  float out[3];
  const float lo[3] = {0.1f, 0.5f, 3.f}, hi[3] = {9.9f, -0.25f, 3.f};
  nz.Normalize(lo, out);
  EXPECT_NEAR(out[0], -1.f, 1e-6f);
  EXPECT_EQ(out[1], 0.5f);  // absolute: unchanged
  EXPECT_EQ(out[2], 0.f);   // degenerate: 0
  nz.Normalize(hi, out);
  EXPECT_NEAR(out[0], 1.f, 1e-6f);
  EXPECT_EQ(out[1], -0.25f);
  const float mid[3] = {5.f, 0.f, 3.f};
  nz.Normalize(mid, out);
  EXPECT_NEAR(out[0], 0.f, 1e-6f);
  const float far[3] = {-4.f, 2.f, 100.f}, far2[3] = {40.f, -3.f, -1.f};
  nz.Normalize(far, out);
  EXPECT_EQ(out[0], -1.f);
  EXPECT_EQ(out[1], 1.f);
  EXPECT_EQ(out[2], 0.f);
  nz.Normalize(far2, out);
  EXPECT_EQ(out[0], 1.f);
  EXPECT_EQ(out[1], -1.f);
  // the inverse inside the range
  float back[3];
  for (int i = 0; i <= 100; ++i) {
    const float s = float(i) / 100.f;
    const float a[3] = {0.1f + 9.8f * s, -1.f + 2.f * s, 3.f};
    nz.Normalize(a, out);
    nz.Unnormalize(out, back);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back[j], a[j], 1e-5f) << i << " " << j;
  }
  const float edge[3] = {-1.f, 1.f, 0.7f};
  nz.Unnormalize(edge, back);
  EXPECT_NEAR(back[0], 0.1f, 1e-6f);
  EXPECT_EQ(back[1], 1.f);
  EXPECT_EQ(back[2], 3.f);  // degenerate: q01
}

TEST(ActionCodecTest, PercentilesInterpolateLikeNumpy) {
  // numpy.quantile([0, 1, 4, 9, ..., 81, 100, 1000], [0.01, 0.99]) = [0.11, 901]
  std::vector<float> x;
  for (int i = 0; i <= 10; ++i) x.push_back(float(i * i));
  x.push_back(1000.f);
  const auto nz = ActionNormalizer::Fit(x.data(), int64_t(x.size()), 1, {false});
  // pos 0.11: 0 + 0.11 * 1; pos 10.89: 100 + 0.89 * 900
  EXPECT_NEAR(nz.low()[0], 0.11f, 1e-5f);
  EXPECT_NEAR(nz.high()[0], 901.f, 1e-3f);
  const float one = 7.f;
  const auto single = ActionNormalizer::Fit(&one, 1, 1, {false});
  EXPECT_EQ(single.low()[0], 7.f);
  EXPECT_EQ(single.high()[0], 7.f);
}

TEST(ActionCodecTest, JsonRoundTrip) {
  const auto nz = FitExample();
  const auto j = nlohmann::json::parse(nz.ToJson().dump());
  const auto back = ActionNormalizer::FromJson(j);
  EXPECT_EQ(back.low(), nz.low());
  EXPECT_EQ(back.high(), nz.high());
  EXPECT_EQ(back.absolute(), nz.absolute());
}

void ExpectRejected(const nlohmann::json& j, const std::string& field) {
  try {
    ActionNormalizer::FromJson(j);
    ADD_FAILURE() << "accepted " << j.dump();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(ActionCodecTest, BadJsonIsRejectedNamingTheField) {
  const auto good = FitExample().ToJson();
  ExpectRejected(nlohmann::json::array(), "object");
  auto j = good;
  j.erase("high");
  ExpectRejected(j, "'high'");
  j = good;
  j["low"] = "x";
  ExpectRejected(j, "'low'");
  j = good;
  j["absolute"] = {true, false};
  ExpectRejected(j, "'absolute'");
  j = good;
  j["absolute"][1] = 1;
  ExpectRejected(j, "'absolute'[1]");
  j = good;
  j["high"][0] = "big";
  ExpectRejected(j, "'high'[0]");
  j = good;
  j["high"][0] = -100.0;
  ExpectRejected(j, "'high'[0]");
  j = good;
  j["low"] = nlohmann::json::array();
  j["high"] = nlohmann::json::array();
  j["absolute"] = nlohmann::json::array();
  ExpectRejected(j, "'low'");
}

TEST(ActionCodecTest, FitRejectsBadInput) {
  std::vector<float> x = {0.f, 1.f, 2.f, std::nanf(""), 4.f, 5.f};
  try {
    ActionNormalizer::Fit(x.data(), 3, 2, {false, false});
    ADD_FAILURE() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  x[3] = INFINITY;
  EXPECT_THROW(ActionNormalizer::Fit(x.data(), 3, 2, {false, false}), Error);
  x[3] = 3.f;
  EXPECT_THROW(ActionNormalizer::Fit(x.data(), 0, 2, {false, false}), Error);
  EXPECT_THROW(ActionNormalizer::Fit(x.data(), 3, 2, {false}), Error);
  EXPECT_NO_THROW(ActionNormalizer::Fit(x.data(), 3, 2, {false, true}));
}

}  // namespace
}  // namespace fdb::nn
