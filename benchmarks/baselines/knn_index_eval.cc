// Recall and score error of the k-NN baseline's pca-rerank index against exact search on a
// collected dataset (docs/baselines.md, "k-NN index"):
//
//   knn_index_eval DATASET_DIR [--window W] [--k K] [--rank R] [--candidates C1,C2,...]
//
// Every third episode (by manifest order) is a query episode, the others are the training
// set. For each candidate count the index is fitted (seed 0) and every query window is
// searched in both sets; the tool prints recall@k over all searches, the largest absolute
// difference of the window scores from exact search, and the scoring wall time of both.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "baselines/embedding_distance.h"
#include "core/dataset.h"
#include "core/error.h"

namespace fdb::baselines {
namespace {

struct Args {
  std::string dir;
  int window = 1, k = 5, rank = KnnConfig{}.rank;
  std::vector<int> candidates = {KnnConfig{}.candidates};
};

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(s + " needs a value");
      return argv[++i];
    };
    if (s == "--window") {
      a.window = std::stoi(value());
    } else if (s == "--k") {
      a.k = std::stoi(value());
    } else if (s == "--rank") {
      a.rank = std::stoi(value());
    } else if (s == "--candidates") {
      a.candidates.clear();
      std::stringstream list(value());
      for (std::string c; std::getline(list, c, ',');) a.candidates.push_back(std::stoi(c));
    } else if (a.dir.empty() && s.rfind("--", 0) != 0) {
      a.dir = s;
    } else {
      throw Error("unknown argument " + s);
    }
  }
  if (a.dir.empty())
    throw Error(
        "usage: knn_index_eval DATASET_DIR [--window W] [--k K] [--rank R] [--candidates C,...]");
  return a;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int Main(const Args& a) {
  const core::Dataset ds = core::OpenDataset(a.dir);
  const std::vector<core::Episode> eps = core::LoadAllEpisodes(ds);
  std::vector<const core::Episode*> train, queries;
  for (size_t i = 0; i < eps.size(); ++i) (i % 3 == 2 ? queries : train).push_back(&eps[i]);
  detector::FitOptions o;
  o.window = a.window;
  o.threads = 2;
  nlohmann::json exact_cfg = {{"k", a.k}, {"index", "exact"}};
  CosineKnn exact(ConfigFromJson<KnnConfig>(exact_cfg, "knn"));
  exact.Fit(train, o);
  std::vector<core::MatrixF> windows;
  for (const auto* e : queries) windows.push_back(detector::PoolWindows(e->embeddings, a.window));
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> want;
  for (const auto& w : windows) want.push_back(exact.ScoreWindows(w));
  const double exact_s = Seconds(t0);
  std::printf(
      "dataset %s: d %d, %zu train episodes (%lld + %lld windows), %zu query episodes, "
      "window %d, k %d, rank %d\n",
      a.dir.c_str(), ds.info.embed_dim, train.size(), (long long)exact.refs(0).rows(),
      (long long)exact.refs(1).rows(), queries.size(), a.window, a.k, a.rank);
  std::printf(
      "| candidates | recall@k | max abs score error | index s | exact s "
      "|\n|---|---|---|---|---|\n");
  for (int c : a.candidates) {
    nlohmann::json cfg = {{"k", a.k}, {"index", "pca-rerank"}, {"rank", a.rank}, {"candidates", c}};
    CosineKnn knn(ConfigFromJson<KnnConfig>(cfg, "knn"));
    knn.Fit(train, o);
    t0 = std::chrono::steady_clock::now();
    double err = 0;
    for (size_t i = 0; i < windows.size(); ++i) {
      const std::vector<float> s = knn.ScoreWindows(windows[i]);
      for (size_t t = 0; t < s.size(); ++t)
        err = std::max(err, double(std::abs(s[t] - want[i][t])));
    }
    const double index_s = Seconds(t0);
    double found = 0, total = 0;
    for (const auto& w : windows)
      for (int s = 0; s < 2; ++s) {
        const double n = double(w.rows());
        found += n * NeighbourRecall(knn.Search(s, w), exact.Search(s, w));
        total += n;
      }
    std::printf("| %d | %.4f | %.3g | %.3f | %.3f |\n", c, found / total, err, index_s, exact_s);
  }
  return 0;
}

}  // namespace
}  // namespace fdb::baselines

int main(int argc, char** argv) {
  try {
    return fdb::baselines::Main(fdb::baselines::Parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "knn_index_eval: %s\n", e.what());
    return 1;
  }
}
