// Pooling, losses (known answers and gradients), config JSON, causality, save / load and the
// bad inputs of issue 4.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "detector/hide_and_seek.h"
#include "nn/gradcheck.h"
#include "test_util.h"

namespace fdb::detector {
namespace {

using testing::Ptrs;
using testing::TinyConfig;
using testing::TinyData;

TEST(PoolWindows, AveragesAndKeepsPartialWindow) {
  core::MatrixF x(5, 2);
  x << 1, 10, 3, 20, 5, 30, 7, 40, 9, 50;
  const core::MatrixF p = PoolWindows(x, 2);
  ASSERT_EQ(p.rows(), 3);
  EXPECT_FLOAT_EQ(p(0, 0), 2);
  EXPECT_FLOAT_EQ(p(1, 1), 35);
  EXPECT_FLOAT_EQ(p(2, 0), 9);  // the partial last window
  EXPECT_EQ(PoolWindows(x, 8).rows(), 1);
  EXPECT_EQ(NumWindows(5, 2), 3);
  EXPECT_THROW(PoolWindows(x, 0), Error);
  EXPECT_THROW(PoolWindows(core::MatrixF(0, 2), 2), Error);
  x(3, 1) = NAN;
  EXPECT_THROW(PoolWindows(x, 2), Error);
  x(3, 1) = INFINITY;
  EXPECT_THROW(PoolWindows(x, 2), Error);
}

TEST(Loss, ProxyOnsetIsSharpestRiseWithinTwoToN) {
  const float s[] = {0.9f, 0.1f, 0.2f, 0.8f, 0.85f};
  EXPECT_EQ(ProxyOnset(s, 5), 3);  // rise 0.6 at 0-based 3
  const float fall[] = {0.5f, 0.4f, 0.3f};
  EXPECT_EQ(ProxyOnset(fall, 3), 1);  // never before index 1 (1-based 2)
  EXPECT_EQ(ProxyOnset(s, 1), -1);
}

TEST(Loss, HandComputedInterAndIntra) {
  // B = 2 (failure, success), T = 3; time-major columns t * 2 + b
  nn::Mat s(1, 6);
  s << 0.2f, 0.3f, 0.1f, 0.6f, 0.7f, 0.4f;  // failure [0.2, 0.1, 0.7], success [0.3, 0.6, 0.4]
  HnsConfig c;
  c.margin_inter = 1.0f;
  c.margin_intra = 0.5f;
  c.lambda_intra = 0.1f;
  nn::Mat ds;
  const LossValue lv = HnsLoss(s, 3, 2, {3, 3}, {true, false}, c, true, &ds);
  // inter: 1 - 0.7 + 0.6 = 0.9; onset = 2 (rise 0.6): post mean 0.7, pre mean 0.15:
  // intra = 0.5 - 0.7 + 0.15 = -0.05 -> 0
  EXPECT_NEAR(lv.inter, 0.9, 1e-6);
  EXPECT_NEAR(lv.intra, 0.0, 1e-6);
  EXPECT_EQ(lv.onset[0], 2);
  EXPECT_NEAR(lv.total, 0.9, 1e-6);
  EXPECT_FLOAT_EQ(ds(0, 4), -1.f);  // failure max
  EXPECT_FLOAT_EQ(ds(0, 3), 1.f);   // success max
  c.margin_intra = 1.0f;            // intra = 1 - 0.7 + 0.15 = 0.45
  const LossValue lv2 = HnsLoss(s, 3, 2, {3, 3}, {true, false}, c, true, &ds);
  EXPECT_NEAR(lv2.intra, 0.45, 1e-6);
  EXPECT_NEAR(lv2.total, 0.9 + 0.1 * 0.45, 1e-6);
  EXPECT_NEAR(ds(0, 0), 0.1 * 0.5, 1e-7);        // pre-onset steps: +lambda / 2
  EXPECT_NEAR(ds(0, 4), -1.f - 0.1f, 1e-6);      // post-onset step and failure max
  // warmup: intra off
  EXPECT_NEAR(HnsLoss(s, 3, 2, {3, 3}, {true, false}, c, false, nullptr).total, 0.9, 1e-6);
}

TEST(Loss, ComponentAblationsAndOnsetProxies) {
  nn::Mat s(1, 6);
  s << 0.2f, 0.3f, 0.1f, 0.6f, 0.7f, 0.4f;  // failure [0.2, 0.1, 0.7], success [0.3, 0.6, 0.4]
  HnsConfig c;
  c.margin_inter = 1.0f;
  c.margin_intra = 1.0f;
  c.lambda_intra = 0.1f;
  nn::Mat ds;
  c.loss = "inter-only";  // intra computed for reporting but not in the total or gradient
  LossValue lv = HnsLoss(s, 3, 2, {3, 3}, {true, false}, c, true, &ds);
  EXPECT_NEAR(lv.total, 0.9, 1e-6);
  EXPECT_FLOAT_EQ(ds(0, 0), 0.f);
  c.loss = "intra-only";  // weight 1, on even during warmup: 1 - 0.7 + 0.15
  lv = HnsLoss(s, 3, 2, {3, 3}, {true, false}, c, false, &ds);
  EXPECT_NEAR(lv.total, 0.45, 1e-6);
  EXPECT_NEAR(ds(0, 0), 0.5, 1e-6);   // pre-onset steps: +1 / 2
  EXPECT_NEAR(ds(0, 4), -1.0, 1e-6);  // post-onset step; no inter gradient on the max
  EXPECT_FLOAT_EQ(ds(0, 3), 0.f);     // success untouched
  c.loss = "hide-and-seek";
  // t_max anchor: the failure's max is at t = 2 (0-based), the same as the spike here; use a
  // curve whose max comes after the spike: failure [0.1, 0.6, 0.7] (spike at 1, peak at 2)
  nn::Mat s2(1, 6);
  s2 << 0.1f, 0.3f, 0.6f, 0.6f, 0.7f, 0.4f;
  c.onset_proxy = "spike";
  EXPECT_EQ(HnsLoss(s2, 3, 2, {3, 3}, {true, false}, c, true, nullptr).onset[0], 1);
  c.onset_proxy = "peak";
  EXPECT_EQ(HnsLoss(s2, 3, 2, {3, 3}, {true, false}, c, true, nullptr).onset[0], 2);
  c.onset_proxy = "oracle";
  const std::vector<int> given{2, -1};
  EXPECT_EQ(HnsLoss(s2, 3, 2, {3, 3}, {true, false}, c, true, nullptr, &given).onset[0], 2);
  const std::vector<int> early{0, -1};  // clamped to [2, N] (1-based)
  EXPECT_EQ(HnsLoss(s2, 3, 2, {3, 3}, {true, false}, c, true, nullptr, &early).onset[0], 1);
  const std::vector<int> unknown{-1, -1};  // unknown: falls back to the spike
  EXPECT_EQ(HnsLoss(s2, 3, 2, {3, 3}, {true, false}, c, true, nullptr, &unknown).onset[0], 1);
  c.onset_proxy = "middle";
  EXPECT_THROW(Validate(c), fdb::Error);
}

TEST(Loss, GradientsMatchFiniteDifferencesWithMasking) {
  for (const std::string loss : {"hide-and-seek", "uniform", "inter-only", "intra-only"}) {
    HnsConfig c;
    c.loss = loss;
    c.margin_intra = 1.0f;
    const int T = 5, B = 4;
    const std::vector<int> len{5, 3, 4, 2};
    const std::vector<bool> failed{true, false, true, false};
    std::vector<float> sv{0.11f, 0.52f, 0.33f, 0.24f, 0.40f, 0.16f, 0.67f, 0.28f, 0.79f, 0.8f,
                          0.31f, 0.9f, 0.43f, 0.9f, 0.55f, 0.9f, 0.62f, 0.9f, 0.9f, 0.9f};
    auto f = [&](const std::vector<float>& v) {
      return HnsLoss(Eigen::Map<const nn::Mat>(v.data(), 1, T * B), T, B, len, failed, c, true, nullptr).total;
    };
    nn::Mat ds;
    HnsLoss(Eigen::Map<const nn::Mat>(sv.data(), 1, T * B), T, B, len, failed, c, true, &ds);
    std::vector<float> g(ds.data(), ds.data() + ds.size());
    EXPECT_LT(nn::CheckGradient(f, sv, g, 100, 1e-3f).rel_error, 1e-2) << loss;
    // padded positions get no gradient
    EXPECT_EQ(ds(0, 3 * B + 1), 0.f);
    EXPECT_EQ(ds(0, 4 * B + 3), 0.f);
  }
}

TEST(Config, JsonRoundTripUnknownKeysAndPresets) {
  HnsConfig c = HnsPreset("pi0-libero");
  EXPECT_EQ(c.window, 8);
  EXPECT_FLOAT_EQ(c.margin_intra, 0.5f);
  EXPECT_FLOAT_EQ(c.lambda_intra, 5e-3f);
  c.context = 0;
  const auto j = ToJson(c);
  EXPECT_EQ(j.at("context"), "all");
  const HnsConfig back = HnsConfigFromJson(j);
  EXPECT_EQ(ToJson(back), j);
  auto bad = j;
  bad["learning_rate"] = 1;
  EXPECT_THROW(HnsConfigFromJson(bad), Error);
  bad = j;
  bad["context"] = 5;
  EXPECT_THROW(HnsConfigFromJson(bad), Error);
  bad = j;
  bad["hidden"] = "big";
  EXPECT_THROW(HnsConfigFromJson(bad), Error);
  EXPECT_THROW(HnsPreset("nope"), Error);
  for (const auto& name : HnsPresetNames()) EXPECT_NO_THROW(Validate(HnsPreset(name)));
  EXPECT_EQ(HnsPreset("openvla-libero").window, 4);
  EXPECT_EQ(HnsPreset("pi05-vlabench").window, 5);
  EXPECT_EQ(HnsPreset("real-robot").context, 8);
}

struct Arch {
  std::string backbone;
  int context;
};
class CausalityTest : public ::testing::TestWithParam<Arch> {};

TEST_P(CausalityTest, LaterWindowsDoNotChangeEarlierScores) {
  const auto data = TinyData();
  HideAndSeek det(TinyConfig(GetParam().backbone, GetParam().context));
  det.Fit(Ptrs(data), {});
  const core::Episode& e = data[0];
  const auto s = det.Score(e);
  ASSERT_EQ(int(s.size()), NumWindows(e.length, 4));
  for (float v : s) EXPECT_TRUE(v >= 0 && v <= 1);
  const int t = 2;  // change every step after window t (0-based: windows 0..t kept)
  core::Episode changed = e;
  for (int k = (t + 1) * 4; k < e.length; ++k) changed.embeddings.row(k).array() += 3.f;
  const auto s2 = det.Score(changed);
  for (int k = 0; k <= t; ++k) EXPECT_FLOAT_EQ(s[size_t(k)], s2[size_t(k)]) << k;
  bool any = false;
  for (size_t k = size_t(t) + 1; k < s.size(); ++k) any |= s[k] != s2[k];
  EXPECT_TRUE(any);
  // a truncated episode scores the same prefix
  core::Episode prefix = e;
  prefix.embeddings = e.embeddings.topRows((t + 1) * 4);
  const auto s3 = det.Score(prefix);
  for (int k = 0; k <= t; ++k) EXPECT_NEAR(s[size_t(k)], s3[size_t(k)], 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Backbones, CausalityTest,
                         ::testing::Values(Arch{"lstm", 0}, Arch{"lstm", 4}, Arch{"gru", 0},
                                           Arch{"transformer", 0}, Arch{"transformer", 4},
                                           Arch{"mlp", 1}),
                         [](const auto& info) {
                           return info.param.backbone + "_ctx" + std::to_string(info.param.context);
                         });

TEST(HideAndSeek, TrainingIsDeterministicAndLossDecreases) {
  const auto data = TinyData(24);
  HnsConfig c = TinyConfig();
  c.epochs = 30;
  HideAndSeek a(c), b(c);
  FitOptions o;
  o.seed = 5;
  a.Fit(Ptrs(data), o);
  b.Fit(Ptrs(data), o);
  EXPECT_EQ(a.params(), b.params());
  const auto& l = a.stats().epoch_loss;
  EXPECT_LT(l.back(), l.front());
  EXPECT_GT(a.stats().flops, 0);
}

TEST(HideAndSeek, SameBitsOnOneAndTwoThreads) {
  // context 16 over 16 x ~20 windows unrolls to > 512 sequences, so the column-chunked
  // element-wise loops and the gathered projection run split over threads
  for (const std::string backbone : {"lstm", "gru"}) {
    const auto data = TinyData(16, 6, 3);
    HnsConfig c = TinyConfig(backbone, 16);
    c.window = 1;
    c.hidden = 24;
    c.epochs = 4;
    c.batch_size = 16;
    FitOptions o;
    o.seed = 2;
    o.window = 1;
    HideAndSeek a(c), b(c);
    o.threads = 1;
    a.Fit(Ptrs(data), o);
    o.threads = 2;
    b.Fit(Ptrs(data), o);
    EXPECT_EQ(a.params(), b.params()) << backbone;
    EXPECT_EQ(a.Score(data[0]), b.Score(data[0])) << backbone;
  }
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("fdb_det_" + name)).string();
}

std::string ReadAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void WriteAll(const std::string& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

TEST(HideAndSeek, KilledFitResumesFromItsCheckpointWithTheSameBits) {
  const auto data = TinyData(24);
  HnsConfig c = TinyConfig("lstm", 4);
  c.epochs = 6;
  c.warmup_epochs = 3;
  FitOptions o;
  o.seed = 5;
  HideAndSeek whole(c);
  whole.Fit(Ptrs(data), o);
  const std::string ck = TempPath("resume.ckpt");
  std::filesystem::remove(ck);
  o.checkpoint = ck;
  o.checkpoint_seconds = 1e9;  // saved only when stopped
  o.stop_after_epochs = 2;
  HideAndSeek a(c);
  try {
    a.Fit(Ptrs(data), o);
    ADD_FAILURE() << "stop_after_epochs did not stop";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(ck), std::string::npos) << e.what();
  }
  EXPECT_FALSE(a.fitted());
  ASSERT_TRUE(std::filesystem::exists(ck));
  // a second interrupted call goes on from epoch 2 to 4, across the end of the warmup
  HideAndSeek b(c);
  EXPECT_THROW(b.Fit(Ptrs(data), o), Error);
  o.stop_after_epochs = 0;
  const std::string saved = ReadAll(ck);
  HideAndSeek r(c);
  r.Fit(Ptrs(data), o);
  EXPECT_EQ(r.params(), whole.params());
  EXPECT_EQ(r.stats().epoch_loss, whole.stats().epoch_loss);
  EXPECT_EQ(r.stats().sequences_backward, whole.stats().sequences_backward);
  EXPECT_EQ(whole.stats().resumed_seconds, 0.0);
  EXPECT_GT(r.stats().resumed_seconds, 0.0);  // the interrupted parts' training time is kept
  EXPECT_GE(r.stats().seconds, r.stats().resumed_seconds);
  EXPECT_EQ(r.Score(data[0]), whole.Score(data[0]));
  EXPECT_FALSE(std::filesystem::exists(ck)) << "a finished fit removes its checkpoint";
  // a checkpoint of another fit (seed) or a corrupted one is ignored: training starts over
  FitOptions o6 = o;
  o6.seed = 6;
  o6.checkpoint.clear();
  HideAndSeek whole6(c);
  whole6.Fit(Ptrs(data), o6);
  ASSERT_NE(whole6.params(), whole.params());
  WriteAll(ck, saved);
  o6.checkpoint = ck;
  HideAndSeek other(c);
  other.Fit(Ptrs(data), o6);
  EXPECT_EQ(other.params(), whole6.params());
  std::string bad = saved;
  bad[bad.size() - 3] ^= 0x21;
  WriteAll(ck, bad);
  HideAndSeek corrupt(c);
  corrupt.Fit(Ptrs(data), o);
  EXPECT_EQ(corrupt.params(), whole.params());
  HnsConfig c7 = c;
  c7.epochs = 7;
  WriteAll(ck, saved);
  HideAndSeek longer(c7), longer_ref(c7);
  longer.Fit(Ptrs(data), o);
  o.checkpoint.clear();
  longer_ref.Fit(Ptrs(data), o);
  EXPECT_EQ(longer.params(), longer_ref.params()) << "a checkpoint of another configuration must be ignored";
  std::filesystem::remove(ck);
}

TEST(SaveLoad, RoundTripAndRejectsBadFiles) {
  const auto data = TinyData();
  HideAndSeek det(TinyConfig());
  det.Fit(Ptrs(data), {});
  const Band band = FitFunctionalBand({det.Score(data[1]), det.Score(data[2]), det.Score(data[3])}, 0.5);
  const std::string path = TempPath("roundtrip.fdbdet");
  det.Save(path, band);
  auto loaded = HideAndSeek::Load(path);
  ASSERT_TRUE(loaded.band.has_value());
  EXPECT_EQ(loaded.band->mu, band.mu);
  EXPECT_DOUBLE_EQ(loaded.band->h, band.h);
  for (const auto& e : data) EXPECT_EQ(loaded.detector->Score(e), det.Score(e));
  const std::string good = ReadAll(path);
  const std::string bad = TempPath("bad.fdbdet");
  // corrupted weight byte
  std::string s = good;
  s[s.size() - 7] ^= 0x5a;
  WriteAll(bad, s);
  EXPECT_THROW(HideAndSeek::Load(bad), Error);
  // truncated
  WriteAll(bad, good.substr(0, good.size() - 10));
  EXPECT_THROW(HideAndSeek::Load(bad), Error);
  // wrong version
  s = good;
  const auto pos = s.find("\"format_version\":1");
  ASSERT_NE(pos, std::string::npos);
  s[pos + 17] = '9';
  WriteAll(bad, s);
  try {
    HideAndSeek::Load(bad);
    ADD_FAILURE() << "wrong version accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
  // wrong dimensions: input_dim changed in the header
  s = good;
  const auto dpos = s.find("\"input_dim\":6");
  ASSERT_NE(dpos, std::string::npos);
  s[dpos + 12] = '7';
  WriteAll(bad, s);
  EXPECT_THROW(HideAndSeek::Load(bad), Error);
  // not a detector file
  WriteAll(bad, "hello");
  EXPECT_THROW(HideAndSeek::Load(bad), Error);
  try {
    HideAndSeek::Load(TempPath("missing.fdbdet"));
    ADD_FAILURE() << "a missing file loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.fdbdet"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  std::remove(bad.c_str());
}

TEST(BadInput, ClearErrors) {
  auto data = TinyData();
  HideAndSeek det(TinyConfig());
  EXPECT_THROW(det.Score(data[0]), Error);  // not fitted
  // no failures / no successes
  std::vector<core::Episode> succ, fail;
  for (const auto& e : data) (e.success ? succ : fail).push_back(e);
  EXPECT_THROW(HideAndSeek(TinyConfig()).Fit(Ptrs(succ), {}), Error);
  EXPECT_THROW(HideAndSeek(TinyConfig()).Fit(Ptrs(fail), {}), Error);
  EXPECT_THROW(HideAndSeek(TinyConfig()).Fit({}, {}), Error);
  // NaN / Inf in training data
  auto nan_data = data;
  nan_data[3].embeddings(2, 1) = NAN;
  EXPECT_THROW(HideAndSeek(TinyConfig()).Fit(Ptrs(nan_data), {}), Error);
  // mixed dims in training
  auto mixed = data;
  mixed[2].embeddings = core::MatrixF::Zero(20, 5);
  EXPECT_THROW(HideAndSeek(TinyConfig()).Fit(Ptrs(mixed), {}), Error);
  det.Fit(Ptrs(data), {});
  core::Episode e = data[0];
  e.embeddings(0, 0) = INFINITY;
  EXPECT_THROW(det.Score(e), Error);
  // an episode shorter than one window still gets one score; an empty one is an error
  e = data[0];
  e.embeddings = data[0].embeddings.topRows(2);
  EXPECT_EQ(det.Score(e).size(), 1u);
  e.embeddings = core::MatrixF(0, 6);
  EXPECT_THROW(det.Score(e), Error);
  // model / data dims disagree
  e.embeddings = core::MatrixF::Zero(8, 7);
  try {
    det.Score(e);
    ADD_FAILURE();
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("dim"), std::string::npos);
  }
  HnsConfig c = TinyConfig();
  c.context = 3;
  EXPECT_THROW(HideAndSeek{c}, Error);
  // calibration set too small for alpha
  EXPECT_THROW(FitFunctionalBand({det.Score(data[1]), det.Score(data[2])}, 0.1), Error);
}

}  // namespace
}  // namespace fdb::detector
