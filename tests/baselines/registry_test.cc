#include "baselines/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.h"
#include "tests/baselines/test_data.h"

namespace fdb::baselines {
namespace {

using nlohmann::json;

// small networks and clusterings so that the sweep stays fast
json TinyConfig(const Method& m) {
  if (m.name == "rnd" || m.name == "logpzo") return {{"hidden", 8}, {"output", 4}, {"epochs", 2}, {"batch_size", 16}};
  if (m.name == "safe-mlp" || m.name == "safe-lstm") return {{"hidden", 8}, {"epochs", 2}, {"batch_size", 4}};
  if (m.name == "pca-kmeans") return {{"components", 3}, {"clusters", 4}};
  return json::object();
}

// the episode with everything at or after step `cut` changed
core::Episode ChangedAfter(const core::Episode& e, int cut) {
  core::Episode x = e;
  for (int t = cut; t < x.embeddings.rows(); ++t) {
    x.embeddings.row(t).array() += 5.f + float(t);
    x.actions.row(t).array() -= 1.f;
    x.token_prob->row(t).setConstant(0.01f);
    x.token_entropy->row(t).setConstant(3.f);
  }
  auto& s = *x.samples;
  const int64_t per = s.shape[1] * s.shape[2] * s.shape[3];
  for (size_t m = 0; m < x.inference_steps.size(); ++m)
    if (x.inference_steps[m] >= cut)
      for (int64_t i = 0; i < per; ++i) s.data[size_t(int64_t(m) * per + i)] = 0.1f * float(i % 3);  // collapsed
  return x;
}

TEST(Registry, NamesAreUniqueAndCoverThePaper) {
  const std::vector<std::string> names = MethodNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const char* want : {"mahalanobis", "knn", "pca-kmeans", "rnd", "logpzo", "cluster-entropy",
                           "eigenscore", "stac", "ace", "safe-lstm", "safe-mlp", "max-nll",
                           "mean-nll", "max-entropy", "mean-entropy"})
    EXPECT_NO_THROW(FindMethod(want)) << want;
  EXPECT_THROW(FindMethod("nope"), Error);
}

TEST(Registry, SearchSpacesAndDefaultsBuild) {
  for (const auto& m : Methods()) {
    EXPECT_FALSE(m.search_space.empty()) << m.name;
    EXPECT_LE(m.search_space.size(), 12u) << m.name;
    EXPECT_NO_THROW(m.make(m.defaults)) << m.name;
    for (const auto& c : m.search_space) {
      EXPECT_NO_THROW(m.make(c)) << m.name << " " << c.dump();
      for (auto it = c.begin(); it != c.end(); ++it) EXPECT_TRUE(m.defaults.contains(it.key())) << m.name;
    }
    EXPECT_EQ(m.make(nullptr)->Name(), m.name);
  }
  EXPECT_THROW(MakeScorer("knn", {{"kk", 3}}), Error);
  EXPECT_THROW(MakeScorer("knn", {{"k", 0}}), Error);
  EXPECT_THROW(MakeScorer("knn", {{"k", "five"}}), Error);
}

// every method: fit on a tiny dataset, score every episode with the right number of finite
// windows, causally, and the same for any thread count
TEST(Registry, SweepFitsAndScoresEveryMethodCausally) {
  const auto eps = testing::TinyData(14, 6, 21);
  std::vector<const core::Episode*> train, test;
  for (size_t i = 0; i < eps.size(); ++i) (i < 10 ? train : test).push_back(&eps[i]);
  const int window = 3;
  for (const auto& m : Methods()) {
    SCOPED_TRACE(m.name);
    EXPECT_EQ(NotApplicableReason(m, eps[0]), "");
    auto scorer = m.make(TinyConfig(m));
    detector::FitOptions o;
    o.window = window;
    o.seed = 5;
    scorer->Fit(train, o);
    auto again = m.make(TinyConfig(m));
    o.threads = 2;
    again->Fit(train, o);
    for (const auto* e : test) {
      const std::vector<float> s = scorer->Score(*e);
      ASSERT_EQ(int(s.size()), detector::NumWindows(int(e->embeddings.rows()), window));
      for (float v : s) EXPECT_TRUE(std::isfinite(v));
      const std::vector<float> s2 = again->Score(*e);
      for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(s2[i], s[i], 1e-4f * (1 + std::abs(s[i]))) << "threads";
      // changing the episode from window k on leaves windows 0..k-1 unchanged
      for (int k : {1, 4}) {
        const std::vector<float> c = scorer->Score(ChangedAfter(*e, k * window));
        ASSERT_EQ(c.size(), s.size());
        for (int i = 0; i < k; ++i) EXPECT_NEAR(c[size_t(i)], s[size_t(i)], 1e-5f * (1 + std::abs(s[size_t(i)]))) << "window " << i << " cut " << k;
        bool changed = false;
        for (size_t i = size_t(k); i < s.size(); ++i) changed = changed || c[i] != s[i];
        EXPECT_TRUE(changed) << "the change after window " << k << " should show";
      }
    }
  }
}

TEST(Registry, MethodsSayWhenTheyDoNotApply) {
  const auto eps = testing::TinyData(10, 4, 22, false);  // embeddings only
  for (const auto& m : Methods()) {
    const std::string why = NotApplicableReason(m, eps[0]);
    if (m.input == Input::kSamples) {
      EXPECT_EQ(why, "no action samples in this dataset") << m.name;
      EXPECT_TRUE(m.multi_sampling);
    } else if (m.input == Input::kTokenProb || m.input == Input::kTokenEntropy) {
      EXPECT_NE(why.find("no token statistics"), std::string::npos) << m.name;
    } else {
      EXPECT_EQ(why, "") << m.name;
      continue;
    }
    // and fitting anyway is an error that names the method, never a silent result
    auto scorer = m.make(TinyConfig(m));
    try {
      scorer->Fit(testing::Ptrs(eps), detector::FitOptions{});
      ADD_FAILURE() << m.name << " fitted without its input";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(m.name), std::string::npos) << e.what();
    }
  }
  core::Episode empty;
  EXPECT_EQ(NotApplicableReason("knn", empty), "no embeddings in this dataset");
}

TEST(Registry, SupervisedMethodsNeedBothClasses) {
  const auto eps = testing::TinyData(10, 4, 23);
  std::vector<const core::Episode*> fails;
  for (const auto& e : eps)
    if (!e.success) fails.push_back(&e);
  ASSERT_FALSE(fails.empty());
  for (const auto& m : Methods()) {
    if (m.family != "ood" && m.family != "classifier") continue;
    auto scorer = m.make(TinyConfig(m));
    try {
      scorer->Fit(fails, detector::FitOptions{});
      ADD_FAILURE() << m.name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no successful episodes"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace fdb::baselines
