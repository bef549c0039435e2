// Synthetic validation (issue 4): on trajectories with a known failure onset, Hide-and-Seek
// localises the onset and beats the uniform-labelling ablation in bACC on held-out data.
#include <gtest/gtest.h>

#include <cmath>

#include "detector/hide_and_seek.h"
#include "detector/metrics.h"
#include "test_util.h"

namespace fdb::detector {
namespace {

using testing::Ptrs;

struct Split {
  std::vector<core::Episode> train, calib, eval;
};

Split MakeSplit() {
  SyntheticOptions o;
  o.episodes = 300;
  o.dim = 16;
  o.min_steps = 60;
  o.max_steps = 100;
  o.seed = 11;
  auto all = MakeSyntheticEpisodes(o);
  Split s;
  for (size_t i = 0; i < all.size(); ++i) (i < 140 ? s.train : i < 200 ? s.calib : s.eval).push_back(all[i]);
  return s;
}

HnsConfig ValidationConfig(const std::string& loss) {
  HnsConfig c;
  c.loss = loss;
  c.hidden = 32;
  c.window = 4;
  c.context = 0;
  c.epochs = 80;
  c.warmup_epochs = 20;
  c.batch_size = 32;
  c.lr = 3e-3f;
  c.weight_decay = 0.01f;
  // the intra loss is what moves the alarm to the onset: with lambda 0.1 / m_o 0.5 the
  // sharpest rise lands 2-5 windows late on this data, with lambda 1 / m_o 1 within 2
  c.margin_intra = 1.0f;
  c.lambda_intra = 1.0f;
  return c;
}

double HeldOutBacc(const HideAndSeek& det, const Split& s) {
  std::vector<std::vector<float>> calib, eval;
  std::vector<bool> failed;
  for (const auto& e : s.calib)
    if (e.success) calib.push_back(det.Score(e));
  for (const auto& e : s.eval) {
    eval.push_back(det.Score(e));
    failed.push_back(!e.success);
  }
  return AverageOverAlphas(calib, eval, failed, FunctionalBandFitter(1)).bacc;
}

TEST(SyntheticValidation, LocalisesOnsetAndBeatsUniformLabelling) {
  const Split s = MakeSplit();
  FitOptions o;
  o.seed = 2;
  o.window = 4;
  HideAndSeek hns(ValidationConfig("hide-and-seek"));
  hns.Fit(Ptrs(s.train), o);
  HideAndSeek uni(ValidationConfig("uniform"));
  uni.Fit(Ptrs(s.train), o);
  // onset localisation on held-out failures: |t_onset - true onset| <= 2 windows
  int hit = 0, n = 0;
  for (const auto& e : s.eval) {
    if (e.success) continue;
    const auto sc = hns.Score(e);
    const int k = ProxyOnset(sc.data(), int(sc.size()));
    const int truth = *e.onset_step / 4;
    hit += std::abs(k - truth) <= 2;
    ++n;
  }
  const double share = double(hit) / n;
  const double b_hns = HeldOutBacc(hns, s), b_uni = HeldOutBacc(uni, s);
  std::printf("onset within 2 windows: %.1f %% of %d failures; bACC hide-and-seek %.3f, uniform %.3f\n",
              100 * share, n, b_hns, b_uni);
  EXPECT_GE(share, 0.7);
  EXPECT_GT(b_hns, b_uni);
}

}  // namespace
}  // namespace fdb::detector
